# One folder per plugin.  Plugins include only the SDK's public headers and
# the libraries under lib/ (never another plugin's files).  Listed by name,
# so a missing folder stops the configure step.
foreach(dir speech blendshape deform export expression gltf_head head life probe render)
  add_subdirectory(${dir})
endforeach()
