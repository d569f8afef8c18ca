# Unit tests of the front end: lexer and parser on inline text.
add_executable(test_lang test_lexer.cpp test_parser.cpp test_grammar.cpp test_csv_table.cpp)
target_link_libraries(test_lang PRIVATE pneumo_lang GTest::gtest_main)
gtest_discover_tests(test_lang)
