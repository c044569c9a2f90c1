"""Model files: glTF 2.0 (.gltf, .glb) through pygltflib and Wavefront OBJ/MTL, read into
rsmgi's plain-numpy Scene. Both refuse malformed input with one line naming the file and
what is wrong (InputError); neither drops anything silently."""
