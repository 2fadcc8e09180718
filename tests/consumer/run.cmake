# Installs the build tree into WORK_DIR/prefix, then builds and runs the consumer project.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
  RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
# consume(NAME DIR EXE): configure, build and run one consumer project against the prefix.
function(consume name dir exe)
  set(build ${WORK_DIR}/${name})
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${dir} -B ${build} -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "${name}: configure failed: ${rc}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "${name}: build failed: ${rc}")
  endif()
  execute_process(COMMAND ${build}/${exe} RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "${name}: run failed: ${rc}")
  endif()
endfunction()

consume(consumer ${SOURCE_DIR} consumer)
consume(core-consumer ${SOURCE_DIR}/core core_consumer)
