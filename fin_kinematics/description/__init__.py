"""The fin's description: xacro parameters, meshes, inertials and the rendered URDF."""
