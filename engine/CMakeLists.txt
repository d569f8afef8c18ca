# The compiler and solvers, one library per pipeline stage.
foreach(stage lang sym flatten structure sim optim control regress api cli)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()
