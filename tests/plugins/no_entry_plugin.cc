// A shared library without ikeer's entry point: loading it must fail with a clear error.
extern "C" int some_other_function() { return 42; }
