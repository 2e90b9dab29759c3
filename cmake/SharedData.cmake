# The data C++ and Python share, each kept in one JSON file that CMake turns
# into a C++ header at configure time and the Python tools load directly:
#   messages/channels.json       -> cdi/messages/channels.h (cdi_generate_channels)
#   sweep/report_columns.json    -> sweep_columns.h, cdi-sweep's rows.csv header (cdi_generate_sweep_columns)
# CMake re-runs the configuration when a data file or template changes. A
# missing key or a value of the wrong form stops the configuration with the
# file, the key and what was expected.
include_guard(GLOBAL)

# cdi_json_get(<out> <file> <text> <expected> <key>...): the value at the
# key path in the JSON <text> read from <file>; fails naming both otherwise.
function(cdi_json_get out file text expected)
  string(JSON value ERROR_VARIABLE err GET "${text}" ${ARGN})
  if(err)
    string(REPLACE ";" "." key "${ARGN}")
    message(FATAL_ERROR "${file}: key ${key}: ${err} (expected ${expected})")
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# cdi_json_length(<out> <file> <text> <key>...): the length of the array at the key path.
function(cdi_json_length out file text)
  string(JSON n ERROR_VARIABLE err LENGTH "${text}" ${ARGN})
  if(err)
    string(REPLACE ";" "." key "${ARGN}")
    message(FATAL_ERROR "${file}: key ${key}: ${err} (expected an array)")
  endif()
  set(${out} "${n}" PARENT_SCOPE)
endfunction()

# cdi_json_check(<file> <key> <value> <regex> <expected>): fails unless value matches regex.
function(cdi_json_check file key value regex expected)
  if(NOT value MATCHES "${regex}")
    message(FATAL_ERROR "${file}: key ${key}: \"${value}\" is not ${expected}")
  endif()
endfunction()

# cdi_json_join(<out> <file> <text> <regex> <expected> <before> <between> <key>...):
# the array of strings at the key path, not empty, each matching <regex> (else
# it fails naming the file, the item's key and <expected>), joined: <before>
# in front of each item, <between> between two.
function(cdi_json_join out file text regex expected before between)
  cdi_json_length(n "${file}" "${text}" ${ARGN})
  string(REPLACE ";" "." key "${ARGN}")
  if(n EQUAL 0)
    message(FATAL_ERROR "${file}: key ${key}: [] (expected an array of at least one item, each ${expected})")
  endif()
  set(joined "")
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    cdi_json_get(item "${file}" "${text}" "${expected}" ${ARGN} ${i})
    cdi_json_check("${file}" "${key}.${i}" "${item}" "${regex}" "${expected}")
    if(i GREATER 0)
      string(APPEND joined "${between}")
    endif()
    string(APPEND joined "${before}${item}")
  endforeach()
  set(${out} "${joined}" PARENT_SCOPE)
endfunction()

# cdi_doc_lines(<out> <file> <text> <key>...): the array of strings at the key
# path as /// comment lines.
function(cdi_doc_lines out file text)
  cdi_json_join(lines "${file}" "${text}" "^[^\n]*$" "a string of one line" "/// " "\n" ${ARGN})
  set(${out} "${lines}" PARENT_SCOPE)
endfunction()

# cdi_pad(<out> <text> <width>): text followed by spaces up to width columns.
function(cdi_pad out text width)
  string(LENGTH "${text}" n)
  set(padded "${text}")
  while(n LESS width)
    string(APPEND padded " ")
    math(EXPR n "${n} + 1")
  endwhile()
  set(${out} "${padded}" PARENT_SCOPE)
endfunction()

# cdi_generate_channels(<json> <template> <output>): writes <output>, the C++
# header of cdi's channel names, traffic classes and default URL, from <json>
# (messages/channels.json) into the placeholders of <template>.
function(cdi_generate_channels json template output)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${json}" "${template}")
  file(READ "${json}" text)
  set(ident "^k[A-Za-z0-9]+$")

  cdi_json_get(CDI_DEFAULT_URL "${json}" "${text}" "the LCM URL, a string" default_url value)
  cdi_json_check("${json}" default_url.value "${CDI_DEFAULT_URL}" "^[^\"\\\\]+$" "a URL without quotes or backslashes")
  cdi_doc_lines(CDI_DEFAULT_URL_DOC "${json}" "${text}" default_url doc)

  # Each declaration with its ///< comment, the comments aligned two columns
  # after the longest declaration (as clang-format aligns them).
  cdi_json_length(classes "${json}" "${text}" traffic_classes)
  set(CDI_TRAFFIC_CLASS_COUNT ${classes})
  set(class_names "")
  set(width 0)
  math(EXPR last "${classes} - 1")
  foreach(pass check write)
    set(CDI_TRAFFIC_CLASSES "")
    foreach(i RANGE ${last})
      cdi_json_get(c "${json}" "${text}" "a constant name kName" traffic_classes ${i} constant)
      cdi_json_check("${json}" traffic_classes.${i}.constant "${c}" "${ident}" "a C++ constant name kName")
      cdi_json_get(o "${json}" "${text}" "the port offset" traffic_classes ${i} offset)
      cdi_json_check("${json}" traffic_classes.${i}.offset "${o}" "^[0-9]+$" "a port offset, an integer >= 0")
      cdi_json_get(d "${json}" "${text}" "a string" traffic_classes ${i} doc)
      set(decl "inline constexpr int ${c} = ${o};")
      if(pass STREQUAL check)
        list(APPEND class_names "${c}")
        string(LENGTH "${decl}" n)
        if(n GREATER width)
          set(width ${n})
        endif()
      else()
        cdi_pad(decl "${decl}" ${width})
        string(APPEND CDI_TRAFFIC_CLASSES "${decl}///< ${d}\n")
      endif()
    endforeach()
    math(EXPR width "${width} + 2")
  endforeach()

  cdi_json_length(channels "${json}" "${text}" channels)
  set(width 0)
  math(EXPR last "${channels} - 1")
  foreach(pass check write)
    set(CDI_CHANNEL_NAMES "")
    set(CDI_CHANNEL_PORTS "")
    foreach(i RANGE ${last})
      cdi_json_get(c "${json}" "${text}" "a constant name kName" channels ${i} constant)
      cdi_json_check("${json}" channels.${i}.constant "${c}" "${ident}" "a C++ constant name kName")
      cdi_json_get(name "${json}" "${text}" "the channel's base name" channels ${i} name)
      cdi_json_check("${json}" channels.${i}.name "${name}" "^[A-Z][A-Z0-9_]*$" "a name of capitals, digits and _")
      cdi_json_get(cls "${json}" "${text}" "a traffic class's constant" channels ${i} class)
      if(NOT cls IN_LIST class_names)
        message(FATAL_ERROR "${json}: key channels.${i}.class: \"${cls}\" is not a constant of traffic_classes (${class_names})")
      endif()
      cdi_json_get(d "${json}" "${text}" "a string" channels ${i} doc)
      set(decl "inline constexpr char ${c}[] = \"${name}\";")
      if(pass STREQUAL check)
        string(LENGTH "${decl}" n)
        if(n GREATER width)
          set(width ${n})
        endif()
      else()
        cdi_pad(decl "${decl}" ${width})
        string(APPEND CDI_CHANNEL_NAMES "${decl}///< ${d}\n")
        string(APPEND CDI_CHANNEL_PORTS "    {${c}, ${cls}},\n")
      endif()
    endforeach()
    math(EXPR width "${width} + 2")
  endforeach()
  string(REGEX REPLACE "\n$" "" CDI_TRAFFIC_CLASSES "${CDI_TRAFFIC_CLASSES}")
  string(REGEX REPLACE "\n$" "" CDI_CHANNEL_NAMES "${CDI_CHANNEL_NAMES}")
  string(REGEX REPLACE "\n$" "" CDI_CHANNEL_PORTS "${CDI_CHANNEL_PORTS}")
  configure_file("${template}" "${output}" @ONLY)
endfunction()

# cdi_json_names(<out> <file> <text> <key>...): the array of column names at
# the key path, joined by commas; each must be a name of letters, digits, _ and @.
function(cdi_json_names out file text)
  cdi_json_join(joined "${file}" "${text}" "^[A-Za-z_][A-Za-z0-9_@]*$" "a column name of letters, digits, _ and @" ""
                "," ${ARGN})
  set(${out} "${joined}" PARENT_SCOPE)
endfunction()

# cdi_generate_sweep_columns(<json> <output>): writes <output>, the C++ header
# of rows.csv's column names, from <json> (sweep/report_columns.json).
function(cdi_generate_sweep_columns json output)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${json}")
  file(READ "${json}" text)
  cdi_json_names(always "${json}" "${text}" rows always)
  cdi_json_names(per_rate "${json}" "${text}" rows per_limit_rate)
  string(REPLACE "," "\", \"" per_rate "${per_rate}")
  foreach(key spatial target_axis last)
    cdi_json_get(name "${json}" "${text}" "a column name" rows ${key})
    cdi_json_check("${json}" "rows.${key}" "${name}" "^[A-Za-z_][A-Za-z0-9_]*$" "a column name of letters, digits and _")
    set(${key} "${name}")
  endforeach()
  set(header "#pragma once\n// Generated by CMake (cmake/SharedData.cmake) from sweep/report_columns.json: the\n")
  string(APPEND header "// columns of rows.csv, in their order (edit that file, not this one).\n\n")
  string(APPEND header "namespace cdi::sweep_columns {\n\n")
  string(APPEND header "/// The columns of every row, comma-separated.\n")
  string(APPEND header "inline constexpr char kAlways[] = \"${always}\";\n")
  string(APPEND header "/// In a sweep with a spatial arm.\n")
  string(APPEND header "inline constexpr char kSpatial[] = \"${spatial}\";\n")
  string(APPEND header "/// In a sweep with a target-rate axis (calibration.target_rates_per_hour).\n")
  string(APPEND header "inline constexpr char kTargetAxis[] = \"${target_axis}\";\n")
  string(APPEND header "/// Each followed by R/h, one column per rate R of limit_rates_per_hour.\n")
  string(APPEND header "inline constexpr const char* kPerLimitRate[] = {\"${per_rate}\"};\n")
  string(APPEND header "/// The last column.\n")
  string(APPEND header "inline constexpr char kLast[] = \"${last}\";\n\n")
  string(APPEND header "}  // namespace cdi::sweep_columns\n")
  set(old "")
  if(EXISTS "${output}")
    file(READ "${output}" old)
  endif()
  if(NOT old STREQUAL header)  # rewritten only when its text changes: no needless recompilation
    file(WRITE "${output}" "${header}")
  endif()
endfunction()
