/*
 * A stand-in for bcryptprimitives.dll's ProcessPrng, which Rust's standard library imports on
 * Windows and Wine 8 does not provide (Windows 10 and later do). Test-only: it is built beside
 * the test programs that run under Wine, never shipped. It fills the buffer from RtlGenRandom
 * (advapi32's SystemFunction036), which Wine has.
 * Build: x86_64-w64-mingw32-gcc -shared -o bcryptprimitives.dll process_prng.c -ladvapi32
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG n = len > 0x7fffffff ? 0x7fffffff : (ULONG)len;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        len -= n;
    }
    return TRUE;
}
