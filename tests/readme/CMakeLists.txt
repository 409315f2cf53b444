# The C++ snippets of README.md are compiled and run, and what each prints must be exactly the
# ```text block that follows it in the README.
#
# At configure time every ```cpp block of README.md becomes one executable
# powdem_readme_snippet_<n> (a complete program, built like the tests: powdem::powdem and the
# development warnings), and the first ```text block after it becomes its expected output.
# Editing README.md re-runs the configure step. The CTest test readme/snippet_<n> (label unit)
# runs the program and compares its stdout with the expected text, character for character.
#
# Why an exact comparison is sound: the snippets print values rounded to 3-4 significant digits;
# the closed-form laws are deterministic, and the Simulation's trajectory is the same to the bit
# at any thread count and instruction set (POWDEM_ARCH with -ffp-contract=off; the engine tests
# it), in Release as in the sanitizer build. A compiler whose libm rounds differently could move a
# chaotic trajectory: the failing test prints the new output to paste into the README.
#
# A ```cpp block without a ```text block after it (before the next ```cpp block) is a configure
# error naming its README line: a snippet nobody checks would rot.

set(_readme "${PROJECT_SOURCE_DIR}/README.md")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_readme}")
file(READ "${_readme}" _text)
# Fences are recognised at the start of a line; a leading newline lets the first line match too.
set(_rest "\n${_text}")
set(_consumed "")  # the part of the README already read, to give line numbers
set(_open_cpp "\n```cpp\n")
set(_open_text "\n```text\n")
set(_close "\n```")
string(LENGTH "${_open_cpp}" _open_cpp_length)
string(LENGTH "${_open_text}" _open_text_length)
set(_gen_dir "${CMAKE_CURRENT_BINARY_DIR}/snippets")
set(_count 0)

# Line (1-based) of README.md at which the text consumed so far ends.
function(_powdem_readme_line consumed out_var)
  string(REGEX MATCHALL "\n" _newlines "${consumed}")
  list(LENGTH _newlines _n)
  set(${out_var} ${_n} PARENT_SCOPE)  # the leading "\n" we added makes this 1-based
endfunction()

# Reads the fenced block whose opening fence (open_length characters) starts at offset `at` of
# _rest: its body, last newline included, into body_var and its first line into line_var; _rest
# and _consumed move past it. A macro: it works on the loop's variables.
macro(_powdem_readme_take_block at open_length kind body_var line_var)
  math(EXPR _cut "${at} + ${open_length}")
  string(SUBSTRING "${_rest}" 0 ${_cut} _head)
  string(APPEND _consumed "${_head}")
  string(SUBSTRING "${_rest}" ${_cut} -1 _rest)
  _powdem_readme_line("${_consumed}" ${line_var})
  string(FIND "${_rest}" "${_close}" _end)
  if(_end EQUAL -1)
    message(FATAL_ERROR "README.md:${${line_var}}: the ```${kind} block is never closed")
  endif()
  math(EXPR _end_with_newline "${_end} + 1")
  string(SUBSTRING "${_rest}" 0 ${_end_with_newline} ${body_var})
  string(SUBSTRING "${_rest}" 0 ${_end} _head)
  string(APPEND _consumed "${_head}")
  string(SUBSTRING "${_rest}" ${_end} -1 _rest)
endmacro()

while(TRUE)
  string(FIND "${_rest}" "${_open_cpp}" _at)
  if(_at EQUAL -1)
    break()
  endif()
  math(EXPR _count "${_count} + 1")
  _powdem_readme_take_block(${_at} ${_open_cpp_length} cpp _code _code_line)

  # The expected output: the next fenced block must be ```text (prose in between is fine).
  string(FIND "${_rest}" "${_open_text}" _text_at)
  string(FIND "${_rest}" "${_open_cpp}" _next_cpp)
  if(_text_at EQUAL -1 OR (NOT _next_cpp EQUAL -1 AND _next_cpp LESS _text_at))
    message(FATAL_ERROR "README.md:${_code_line}: the ```cpp block has no ```text block with its output "
                        "after it; tests/readme checks every snippet against the output the README shows")
  endif()
  _powdem_readme_take_block(${_text_at} ${_open_text_length} text _expected _output_line)

  # Written through configure_file(COPYONLY) so that an unchanged snippet is not rebuilt.
  set(_source "${_gen_dir}/readme_snippet_${_count}.cpp")
  set(_expected_file "${_gen_dir}/readme_snippet_${_count}.expected.txt")
  file(WRITE "${_gen_dir}/tmp/readme_snippet_${_count}.cpp"
       "// Generated from README.md line ${_code_line} by tests/readme/CMakeLists.txt: edit the README.\n#line ${_code_line} \"README.md\"\n${_code}")
  configure_file("${_gen_dir}/tmp/readme_snippet_${_count}.cpp" "${_source}" COPYONLY)
  file(WRITE "${_expected_file}" "${_expected}")

  set(_target powdem_readme_snippet_${_count})
  add_executable(${_target} "${_source}")
  target_link_libraries(${_target} PRIVATE powdem::powdem)
  add_test(NAME readme/snippet_${_count}
           COMMAND "${CMAKE_COMMAND}" "-DEXE=$<TARGET_FILE:${_target}>" "-DEXPECTED=${_expected_file}"
                   "-DWHERE=README.md:${_code_line} (output expected at README.md:${_output_line})"
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/compare_output.cmake")
  set_tests_properties(readme/snippet_${_count} PROPERTIES LABELS "unit;readme")
  list(APPEND _powdem_readme_targets ${_target})
endwhile()

if(_count EQUAL 0)
  message(FATAL_ERROR "README.md has no ```cpp block: tests/readme expects the README's examples of the library")
endif()
add_custom_target(powdem_readme_snippets DEPENDS ${_powdem_readme_targets})
message(STATUS "powdem: ${_count} README snippet(s) compiled and checked against their output")
