# Tests of the haptics module.
