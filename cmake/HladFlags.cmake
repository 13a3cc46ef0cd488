# Compiler rules for the firmware and HAL core (the design card): C++17, no exceptions, no RTTI,
# no thread-safe statics (they pull in __cxa_guard_*), every warning an error.
set(HLAD_CORE_FLAGS
  -fno-exceptions -fno-rtti -fno-threadsafe-statics
  -Wall -Wextra -Wconversion -Wsign-conversion -Wshadow -Werror)

# Host tools and tests: warnings on, standard library allowed.
set(HLAD_HOST_FLAGS -Wall -Wextra -Wshadow)

function(hlad_core_target target)
  target_compile_options(${target} PRIVATE ${HLAD_CORE_FLAGS})
  target_compile_features(${target} PUBLIC cxx_std_17)
endfunction()

function(hlad_host_target target)
  target_compile_options(${target} PRIVATE ${HLAD_HOST_FLAGS})
endfunction()
