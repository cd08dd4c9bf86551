//! Rule unit tests on YAML fact fixtures.
