# Tests of the app module.
