# Compiler options for powdem's own development targets (tests, examples, benchmarks).
# They are never attached to the powdem INTERFACE target, so consumers and the installed
# package see none of them.
#
#   powdem_enable_dev_options()          all targets defined from here on in the calling
#                                        directory and its subdirectories get the options
#   powdem_target_dev_options(<target>)  one target, e.g. one defined elsewhere
#
# POWDEM_SANITIZE=ON: -fsanitize=address,undefined -fno-omit-frame-pointer
#   -fno-sanitize-recover=all (a UB report fails the test) and -D_GLIBCXX_ASSERTIONS
#   (bounds-checked std::vector::operator[] etc.; ABI-compatible with code built without it).
#   Optimisation is left to the build type (scripts/test uses Debug with -Og -g1).
# POWDEM_WERROR=ON: -Werror.
# POWDEM_ARCH=<cpu> (default native): -march=<cpu> -ffp-contract=off; empty for the compiler's
#   default (baseline x86-64: SSE2, where the contact lanes are not used).

include_guard(GLOBAL)

set(POWDEM_DEV_COMPILE_OPTIONS "")
set(POWDEM_DEV_LINK_OPTIONS "")

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  list(APPEND POWDEM_DEV_COMPILE_OPTIONS -Wall -Wextra -Wpedantic)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
     AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 false positive inside libstdc++ for `"literal" + std::string` at -O2
    # (GCC PR 105651: "accessing 9223372036854775810 or more bytes ... may overlap").
    list(APPEND POWDEM_DEV_COMPILE_OPTIONS -Wno-restrict)
  endif()
  if(POWDEM_WERROR)
    list(APPEND POWDEM_DEV_COMPILE_OPTIONS -Werror)
  endif()
  if(POWDEM_ARCH)
    include(CheckCXXCompilerFlag)
    check_cxx_compiler_flag("-march=${POWDEM_ARCH}" POWDEM_HAVE_MARCH_FLAG)
    if(POWDEM_HAVE_MARCH_FLAG)
      # No fused multiply-adds: every operation rounds as on baseline x86-64, so a trajectory is
      # the same to the bit on any build (the SIMD lanes change the speed, not the numbers), and
      # the ulp-level tests of the laws see the arithmetic they were written for.
      list(APPEND POWDEM_DEV_COMPILE_OPTIONS "-march=${POWDEM_ARCH}" -ffp-contract=off)
    else()
      message(WARNING "powdem: the compiler refuses -march=${POWDEM_ARCH} (POWDEM_ARCH); building for its default")
    endif()
  endif()
  if(POWDEM_SANITIZE)
    set(_powdem_sanitizers -fsanitize=address,undefined)
    list(APPEND POWDEM_DEV_COMPILE_OPTIONS ${_powdem_sanitizers} -fno-omit-frame-pointer
         -fno-sanitize-recover=all -D_GLIBCXX_ASSERTIONS)
    list(APPEND POWDEM_DEV_LINK_OPTIONS ${_powdem_sanitizers} -fno-sanitize-recover=all)
  endif()
elseif(MSVC)
  list(APPEND POWDEM_DEV_COMPILE_OPTIONS /W4 /permissive-)
  if(POWDEM_WERROR)
    list(APPEND POWDEM_DEV_COMPILE_OPTIONS /WX)
  endif()
  if(POWDEM_SANITIZE)
    list(APPEND POWDEM_DEV_COMPILE_OPTIONS /fsanitize=address)
  endif()
else()
  if(POWDEM_SANITIZE)
    message(WARNING "powdem: POWDEM_SANITIZE is not supported for ${CMAKE_CXX_COMPILER_ID}; ignored")
  endif()
endif()

function(powdem_enable_dev_options)
  add_compile_options(${POWDEM_DEV_COMPILE_OPTIONS})
  add_link_options(${POWDEM_DEV_LINK_OPTIONS})
endfunction()

function(powdem_target_dev_options target)
  target_compile_options(${target} PRIVATE ${POWDEM_DEV_COMPILE_OPTIONS})
  target_link_options(${target} PRIVATE ${POWDEM_DEV_LINK_OPTIONS})
endfunction()
