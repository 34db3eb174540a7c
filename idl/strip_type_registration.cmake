# Run with cmake -P after fastddsgen: removes the `register<File>Types();` call that fastddsgen 2.3
# puts into EVERY default constructor of a -typeobject build. It re-adds every TypeObject of the
# file on each construction (~60 us for this IDL), which made deserializing a correction table
# of 8000 nodes take 0.5 s and every sample a reader takes pay it. colocate::dds::Participant
# registers the TypeObjects once per process instead (what content filters need).
# Inputs: -DFILE=<generated .cxx> -DFUNCTION=<register function name>
file(READ "${FILE}" text)
string(REPLACE "    // Just to register all known types\n    ${FUNCTION}();\n"
               "    // (TypeObject registration removed: colocate::dds registers once per process)\n"
               text "${text}")
string(FIND "${text}" "    ${FUNCTION}();" left)
if(NOT left EQUAL -1)
  message(FATAL_ERROR "strip_type_registration: a call of ${FUNCTION}() is left in ${FILE}; "
                      "has fastddsgen's output changed?")
endif()
file(WRITE "${FILE}" "${text}")
