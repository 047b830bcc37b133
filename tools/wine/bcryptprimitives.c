/* Test-only stand-in for Windows 10's bcryptprimitives.dll, which Wine 8
 * lacks. Rust's standard library imports ProcessPrng from it to seed
 * HashMap; the cargo test harness reaches that code, the shipped FMU DLLs do
 * not. Built by scripts/setup-cross.sh and copied beside the Windows test
 * executables only; never packaged. RtlGenRandom (SystemFunction036 in
 * advapi32) is the older system CSPRNG entry point that Wine implements. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length)
{
    while (length > 0) {
        ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk))
            return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
