# Target-scoped options shared by every semvtr target: warnings and the optional sanitizers.
function(semvtr_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(SEMVTR_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
