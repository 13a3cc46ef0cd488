# Build-time generators run on the build machine. In the host build they are targets of this
# build; in the cross build they are the host build's executables (HLAD_HOST_BIN).
set(HLAD_HOST_BIN "" CACHE PATH "Host build's bin/ folder with the generators (cross builds only)")

# hlad_tool(<var> <name>): the command to run generator <name>, and what to depend on.
function(hlad_tool var name)
  if(CMAKE_CROSSCOMPILING)
    if(NOT HLAD_HOST_BIN OR NOT EXISTS "${HLAD_HOST_BIN}/${name}")
      message(FATAL_ERROR "cross build needs the host generator ${name}: build the host first "
                          "(make build) and pass -DHLAD_HOST_BIN=<host build>/bin")
    endif()
    set(${var} "${HLAD_HOST_BIN}/${name}" PARENT_SCOPE)
    set(${var}_DEPENDS "${HLAD_HOST_BIN}/${name}" PARENT_SCOPE)
  else()
    set(${var} "$<TARGET_FILE:${name}>" PARENT_SCOPE)
    set(${var}_DEPENDS ${name} PARENT_SCOPE)
  endif()
endfunction()
