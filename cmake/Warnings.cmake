# steadyfeed_set_warnings(target): the project's warning level, errors when STEADYFEED_WERROR.
function(steadyfeed_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(STEADYFEED_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()
