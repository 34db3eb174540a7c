# The layering rules of Colocate, checked over the sources (README.md, "Layout"):
#   calib/    Eigen and Ceres only: includes calib/ and nothing of DDS, SQLite or nlohmann-json.
#   storage/  SQLite and its own headers; its vocabulary (names, measurements, results,
#             sessions, errors) may be used by every layer.
#   idl/      the generated types, calib/, storage's vocabulary and idl/ itself.
#             The single exception: idl/cli (the command-line parser both programs share)
#             includes the standard library only.
#   server/   idl/, calib/, storage/ and server/; never clients/.
#   clients/  idl/, calib/, storage's vocabulary and clients/; never server/. The CLI's `db`
#             commands (clients/cli/db_command.cpp) may use the store itself, and the stored
#             results the report reads with --db (clients/cli/stored_results_db.cpp) a Reader.
#             clients/devices (serial ports, device protocols) includes calib/ and
#             clients/devices only: the simulators and the CLI use it, never the reverse.
#             clients/acquire (stillness, coverage) includes calib/, clients/devices and itself.
# And in CMake: nothing under idl/ or server/ links a clients/ library (colocate_io*,
# colocate_sim*, colocate_client, colocate_child_process), so colocate-server links no
# simulator and no file-format code.
#
# Usage: cmake -DROOT=<source tree> -P check_layering.cmake
# Prints one line per broken rule, naming the file, the line and the include, and fails.
if(NOT DEFINED ROOT)
  message(FATAL_ERROR "check_layering: pass -DROOT=<source tree>")
endif()

set(storage_vocabulary
    storage/names.hpp storage/measurements.hpp storage/results.hpp storage/sessions.hpp
    storage/errors.hpp)
# Angle-bracket includes that name a library a layer must not use.
set(dds_headers "^(fastdds|fastrtps|fastcdr)/")
set(sqlite_headers "^sqlite3\\.h$")
set(json_headers "^nlohmann/")
set(math_headers "^(Eigen|ceres|unsupported/Eigen)/")

set(violations 0)

# layer_allows(<result> <include> <allowed...>): whether `include` starts with one of the
# allowed prefixes (a prefix ending in .hpp must match exactly).
function(layer_allows result include)
  set(ok FALSE)
  foreach(prefix IN LISTS ARGN)
    if(prefix MATCHES "\\.hpp$")
      if(include STREQUAL prefix)
        set(ok TRUE)
      endif()
    else()
      string(LENGTH "${prefix}" n)
      string(SUBSTRING "${include}" 0 ${n} head)
      if(head STREQUAL prefix)
        set(ok TRUE)
      endif()
    endif()
  endforeach()
  set(${result} ${ok} PARENT_SCOPE)
endfunction()

function(report file line include why)
  file(RELATIVE_PATH rel "${ROOT}" "${file}")
  message("layering: ${rel}:${line} includes \"${include}\": ${why}")
  math(EXPR v "${violations} + 1")
  set(violations ${v} PARENT_SCOPE)
endfunction()

# check_layer(<dir> <rule text> QUOTED <prefixes...> ANGLE_FORBIDDEN <regexes...>)
function(check_layer dir rule)
  cmake_parse_arguments(L "" "" "QUOTED;ANGLE_FORBIDDEN;EXCEPT" ${ARGN})
  if(EXISTS "${ROOT}/${dir}" AND NOT IS_DIRECTORY "${ROOT}/${dir}")
    set(sources "${ROOT}/${dir}")
  else()
    file(GLOB_RECURSE sources LIST_DIRECTORIES false "${ROOT}/${dir}/*.hpp" "${ROOT}/${dir}/*.cpp"
         "${ROOT}/${dir}/*.h" "${ROOT}/${dir}/*.cc")
  endif()
  foreach(file IN LISTS sources)
    file(RELATIVE_PATH rel "${ROOT}" "${file}")
    set(skip FALSE)
    foreach(except IN LISTS L_EXCEPT)
      if(rel MATCHES "${except}")
        set(skip TRUE)
      endif()
    endforeach()
    if(skip)
      continue()
    endif()
    file(STRINGS "${file}" lines)
    set(number 0)
    foreach(text IN LISTS lines)
      math(EXPR number "${number} + 1")
      if(text MATCHES "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\"")
        set(include "${CMAKE_MATCH_1}")
        layer_allows(ok "${include}" ${L_QUOTED})
        if(NOT ok)
          report("${file}" ${number} "${include}" "${rule}")
        endif()
      elseif(text MATCHES "^[ \t]*#[ \t]*include[ \t]*<([^>]+)>")
        set(include "${CMAKE_MATCH_1}")
        foreach(pattern IN LISTS L_ANGLE_FORBIDDEN)
          if(include MATCHES "${pattern}")
            report("${file}" ${number} "${include}" "${rule}")
          endif()
        endforeach()
      endif()
    endforeach()
  endforeach()
  set(violations ${violations} PARENT_SCOPE)
endfunction()

check_layer(calib "calib/ uses Eigen and Ceres only (no DDS, SQLite, nlohmann-json)"
            QUOTED calib/
            ANGLE_FORBIDDEN "${dds_headers}" "${sqlite_headers}" "${json_headers}")
check_layer(storage "storage/ uses SQLite and its own headers only"
            QUOTED storage/
            ANGLE_FORBIDDEN "${dds_headers}" "${math_headers}")
check_layer(idl "idl/ may include the generated types, calib/, storage's vocabulary and idl/"
            QUOTED idl/ calib/ ${storage_vocabulary}
            ANGLE_FORBIDDEN "${sqlite_headers}"
            EXCEPT "^idl/cli/")
check_layer(idl/cli "idl/cli (the shared command-line parser) includes the standard library only"
            QUOTED idl/cli/
            ANGLE_FORBIDDEN "${dds_headers}" "${sqlite_headers}" "${json_headers}"
                            "${math_headers}")
check_layer(server "server/ may include idl/, calib/, storage/ and server/ only"
            QUOTED idl/ calib/ storage/ server/)
check_layer(clients "clients/ may include idl/, calib/, storage's vocabulary and clients/"
            QUOTED idl/ calib/ clients/ ${storage_vocabulary}
            ANGLE_FORBIDDEN "${sqlite_headers}"
            EXCEPT "^clients/cli/(db_command|stored_results_db)\\.cpp$")
check_layer(clients/devices
            "clients/devices/ (device readers) includes calib/ and clients/devices/ only: no DDS, SQLite, JSON, simulator or client library"
            QUOTED clients/devices/ calib/
            ANGLE_FORBIDDEN "${dds_headers}" "${sqlite_headers}" "${json_headers}")
check_layer(clients/acquire
            "clients/acquire/ (the guided acquisition's logic) includes calib/, clients/devices/ and clients/acquire/ only"
            QUOTED clients/acquire/ clients/devices/ calib/
            ANGLE_FORBIDDEN "${dds_headers}" "${sqlite_headers}" "${json_headers}")
check_layer(clients/cli/db_command.cpp
            "the CLI's db commands may use the store, never server/"
            QUOTED idl/ calib/ clients/ storage/)
check_layer(clients/cli/stored_results_db.cpp
            "the report's database reads may use the store, never server/"
            QUOTED idl/ calib/ clients/ storage/)

# CMake: idl/ and server/ link no clients/ library.
file(GLOB_RECURSE cmake_files LIST_DIRECTORIES false "${ROOT}/idl/CMakeLists.txt"
     "${ROOT}/idl/*/CMakeLists.txt" "${ROOT}/server/CMakeLists.txt" "${ROOT}/server/*/CMakeLists.txt")
foreach(file IN LISTS cmake_files)
  file(STRINGS "${file}" lines)
  set(number 0)
  foreach(text IN LISTS lines)
    math(EXPR number "${number} + 1")
    string(REGEX REPLACE "#.*$" "" code "${text}")
    if(code MATCHES "(colocate_io[a-z_]*|colocate_sim[a-z_]*|colocate_client|colocate_child_process)")
      file(RELATIVE_PATH rel "${ROOT}" "${file}")
      message("layering: ${rel}:${number} links \"${CMAKE_MATCH_1}\": idl/ and server/ link no "
              "clients/ library")
      math(EXPR violations "${violations} + 1")
    endif()
  endforeach()
endforeach()

if(violations GREATER 0)
  message(FATAL_ERROR "layering: ${violations} rule(s) broken")
endif()
message("layering: every include and link follows the rules")
