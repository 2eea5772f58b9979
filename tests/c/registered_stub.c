/*
 * A library that exports `fmi_registered_fmu`, the symbol 543e885's FMU binaries found
 * their model by through the dynamic linker (issue 29, defect 1): preloaded with global
 * binding by tests/c/interpose.c, it must not be called by any FMU binary loaded after it.
 * Calling it aborts, so that a binary that still binds to it fails loudly.
 * Build: cc -shared -fPIC registered_stub.c -o stub.so   (Windows: x86_64-w64-mingw32-gcc -shared)
 */
#include <stdio.h>
#include <stdlib.h>

#ifdef _WIN32
__declspec(dllexport)
#endif
const void *fmi_registered_fmu(void) {
    fprintf(stderr, "registered_stub: fmi_registered_fmu was called: a binary bound to another library's model\n");
    abort();
}
