# ColorVolTesting: color image baselines in any project's CTest.
#
#   colorvol_add_color_baseline_test(
#     NAME <test>                 # the CTest name
#     BASELINE <file>             # the stored baseline (any format OpenImageIO reads)
#     TEST <file>                 # the image the code under test wrote
#     [TOLERANCE <t>]             # largest allowed difference of a channel, in [0, 1] of the
#                                 # format's range (default 0; 0.0079 is 2 8-bit codes)
#     [DIFF <file>]               # also write |BASELINE - TEST| (times 8) there, for looking
#     [EXPECT_DIFFERENT]          # a negative control: passes only when the two differ (exit code
#                                 # 1), never when either is missing or unreadable
#     [FIXTURES_REQUIRED <f>...]  # the fixtures whose setup writes TEST
#     [LABELS <label>...]
#     [COMMAND <colorvol>])       # the colorvol tool (default: the ColorVol::colorvol target)
#
# The test runs `colorvol compare BASELINE TEST`: channel by channel, so that pure blue and an
# equally bright red differ (ITK's test driver compares color images as luminance). It passes
# when both have the same size and channels and no channel differs by more than the tolerance;
# its output is one line with each channel's largest difference and the pixels beyond it.
# find_package(ColorVol) includes this file; a ColorVol build tree includes it for its own tests.

function(colorvol_add_color_baseline_test)
  cmake_parse_arguments(PARSE_ARGV 0 arg "EXPECT_DIFFERENT" "NAME;BASELINE;TEST;TOLERANCE;DIFF;COMMAND"
    "FIXTURES_REQUIRED;LABELS")
  foreach(required NAME BASELINE TEST)
    if(NOT arg_${required})
      message(FATAL_ERROR "colorvol_add_color_baseline_test: ${required} is required")
    endif()
  endforeach()
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "colorvol_add_color_baseline_test(${arg_NAME}): unknown arguments '${arg_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT DEFINED arg_TOLERANCE)
    set(arg_TOLERANCE 0)
  endif()
  if(NOT arg_TOLERANCE MATCHES "^([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?$")
    message(FATAL_ERROR
      "colorvol_add_color_baseline_test(${arg_NAME}): TOLERANCE expects a number >= 0, got '${arg_TOLERANCE}'")
  endif()
  if(arg_COMMAND)
    set(tool ${arg_COMMAND})
  elseif(TARGET ColorVol::colorvol)
    set(tool $<TARGET_FILE:ColorVol::colorvol>)
  else()
    message(FATAL_ERROR
      "colorvol_add_color_baseline_test(${arg_NAME}): no ColorVol::colorvol target; find_package(ColorVol) or pass COMMAND")
  endif()
  set(diff)
  if(arg_DIFF)
    set(diff --diff ${arg_DIFF})
  endif()
  add_test(NAME ${arg_NAME} COMMAND ${tool} compare ${arg_BASELINE} ${arg_TEST} --tolerance ${arg_TOLERANCE} ${diff})
  if(arg_EXPECT_DIFFERENT)
    # "differ" begins the line only when both were read and compared (exit code 1).
    set_tests_properties(${arg_NAME} PROPERTIES PASS_REGULAR_EXPRESSION "(^|\n)differ[ :]")
  endif()
  if(arg_FIXTURES_REQUIRED)
    set_tests_properties(${arg_NAME} PROPERTIES FIXTURES_REQUIRED "${arg_FIXTURES_REQUIRED}")
  endif()
  if(arg_LABELS)
    set_tests_properties(${arg_NAME} PROPERTIES LABELS "${arg_LABELS}")
  endif()
endfunction()
