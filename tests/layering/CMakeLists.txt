# The layering check: no stage includes a header of a later stage (tests/layering/check_layering.sh
# lists the stages and their order). The self-test plants back-includes in a scratch tree.
add_test(NAME Layering.NoStageIncludesALaterOne
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${PROJECT_SOURCE_DIR})
add_test(NAME Layering.CheckReportsPlantedBackIncludes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh --self-test)
