# Run with cmake -P: fastddsgen into a scratch directory, checked, then moved into place.
# fastddsgen (a JVM) has twice, on a loaded machine, left its output without
# colocatePubSubTypes.cxx and still let the build go on to fail later with a missing file; here a
# missing or empty output is retried once and then fails naming the file, and the outputs
# appear together or not at all (a rerun of ninja regenerates, never builds a half set).
# Inputs: -DFASTDDSGEN=<program> -DIDL=<colocate.idl> -DOUT=<dir> -DSTRIP=<strip script>
#         -DOUTPUTS=<;-separated file names expected in OUT>
get_filename_component(stem "${IDL}" NAME_WE)
set(scratch "${OUT}.tmp")
foreach(attempt 1 2)
  file(REMOVE_RECURSE "${scratch}")
  file(MAKE_DIRECTORY "${scratch}")
  execute_process(COMMAND "${FASTDDSGEN}" -typeobject -replace -d "${scratch}" "${IDL}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  set(missing "")
  foreach(name IN LISTS OUTPUTS)
    if(NOT EXISTS "${scratch}/${name}")
      list(APPEND missing "${name}")
    else()
      file(SIZE "${scratch}/${name}" size)
      if(size EQUAL 0)
        list(APPEND missing "${name} (empty)")
      endif()
    endif()
  endforeach()
  if(rc EQUAL 0 AND missing STREQUAL "")
    break()
  endif()
  message(WARNING "fastddsgen attempt ${attempt} on ${IDL}: exit ${rc}, missing: ${missing}\n${log}")
  if(attempt EQUAL 2)
    message(FATAL_ERROR "fastddsgen did not generate ${missing} from ${IDL} (exit ${rc})")
  endif()
endforeach()
execute_process(COMMAND "${CMAKE_COMMAND}" -DFILE=${scratch}/${stem}.cxx
                        -DFUNCTION=register${stem}Types -P "${STRIP}"
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "strip_type_registration failed on ${scratch}/${stem}.cxx")
endif()
file(REMOVE_RECURSE "${OUT}")
file(RENAME "${scratch}" "${OUT}")
