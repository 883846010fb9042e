# Stages the add-on (DESIGN.md, "The Blender add-on"): the Python files of
# addon/a2b_blender, the compiled _a2b, a build_info.json saying what it was
# built with; then zips the folder as an installable add-on. Run by the
# stage_addon target with -DSOURCE -DSTAGE -DMODULE -DZIP -DVERSION -DPYTHON
# -DCOMPILER -DROOT.
file(REMOVE_RECURSE ${STAGE})
file(COPY ${SOURCE}/ DESTINATION ${STAGE} PATTERN "__pycache__" EXCLUDE)
file(COPY ${MODULE} DESTINATION ${STAGE})
# The rigs and the shipped models travel with the add-on.
file(COPY ${ROOT}/rigs/ DESTINATION ${STAGE}/rigs FILES_MATCHING PATTERN "*.json")
file(GLOB MODELS ${ROOT}/models/*.safetensors)
if(MODELS)
  file(COPY ${MODELS} DESTINATION ${STAGE}/models)
endif()
execute_process(COMMAND git -C ${ROOT} rev-parse --short HEAD OUTPUT_VARIABLE COMMIT
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT COMMIT)
  set(COMMIT "unknown")
endif()
string(TIMESTAMP BUILT "%Y-%m-%dT%H:%M:%SZ" UTC)
file(WRITE ${STAGE}/build_info.json
"{\n  \"a2b_version\": \"${VERSION}\",\n  \"python\": \"${PYTHON}\",\n  \"compiler\": \"${COMPILER}\",\n  \"commit\": \"${COMMIT}\",\n  \"platform\": \"linux-x64\",\n  \"built\": \"${BUILT}\"\n}\n")
get_filename_component(STAGE_PARENT ${STAGE} DIRECTORY)
get_filename_component(STAGE_NAME ${STAGE} NAME)
file(REMOVE ${ZIP})
execute_process(COMMAND ${CMAKE_COMMAND} -E tar cf ${ZIP} --format=zip ${STAGE_NAME}
                WORKING_DIRECTORY ${STAGE_PARENT} RESULT_VARIABLE ZIP_RESULT)
if(NOT ZIP_RESULT EQUAL 0)
  message(FATAL_ERROR "could not write ${ZIP}")
endif()
