/*
 * Compiles only if every fmi2* declaration of the generated wormgear.h agrees with the
 * official FMI 2.0 headers shipped with fmpy (fmpy/c-code): the official header is
 * included first, so a differing prototype is a "conflicting types" error, and each
 * function is also assigned to a pointer of the official function type.
 * Build: cc -std=c11 -Wall -Wextra -Werror -I<fmpy>/c-code -Iinclude -c header_check.c
 */
#include "fmi2Functions.h"
#include "wormgear.h"

#define CHECK(name) fmi2##name##TYPE *name;

struct all_fmi2_functions {
    CHECK(GetTypesPlatform)
    CHECK(GetVersion)
    CHECK(SetDebugLogging)
    CHECK(Instantiate)
    CHECK(FreeInstance)
    CHECK(SetupExperiment)
    CHECK(EnterInitializationMode)
    CHECK(ExitInitializationMode)
    CHECK(Terminate)
    CHECK(Reset)
    CHECK(GetReal)
    CHECK(GetInteger)
    CHECK(GetBoolean)
    CHECK(GetString)
    CHECK(SetReal)
    CHECK(SetInteger)
    CHECK(SetBoolean)
    CHECK(SetString)
    CHECK(GetFMUstate)
    CHECK(SetFMUstate)
    CHECK(FreeFMUstate)
    CHECK(SerializedFMUstateSize)
    CHECK(SerializeFMUstate)
    CHECK(DeSerializeFMUstate)
    CHECK(GetDirectionalDerivative)
    CHECK(SetRealInputDerivatives)
    CHECK(GetRealOutputDerivatives)
    CHECK(DoStep)
    CHECK(CancelStep)
    CHECK(GetStatus)
    CHECK(GetRealStatus)
    CHECK(GetIntegerStatus)
    CHECK(GetBooleanStatus)
    CHECK(GetStringStatus)
};

#undef CHECK
#define CHECK(name) fmi2##name,

int wormgear_header_check(void);
int wormgear_header_check(void) {
    const struct all_fmi2_functions f = {
    CHECK(GetTypesPlatform)
    CHECK(GetVersion)
    CHECK(SetDebugLogging)
    CHECK(Instantiate)
    CHECK(FreeInstance)
    CHECK(SetupExperiment)
    CHECK(EnterInitializationMode)
    CHECK(ExitInitializationMode)
    CHECK(Terminate)
    CHECK(Reset)
    CHECK(GetReal)
    CHECK(GetInteger)
    CHECK(GetBoolean)
    CHECK(GetString)
    CHECK(SetReal)
    CHECK(SetInteger)
    CHECK(SetBoolean)
    CHECK(SetString)
    CHECK(GetFMUstate)
    CHECK(SetFMUstate)
    CHECK(FreeFMUstate)
    CHECK(SerializedFMUstateSize)
    CHECK(SerializeFMUstate)
    CHECK(DeSerializeFMUstate)
    CHECK(GetDirectionalDerivative)
    CHECK(SetRealInputDerivatives)
    CHECK(GetRealOutputDerivatives)
    CHECK(DoStep)
    CHECK(CancelStep)
    CHECK(GetStatus)
    CHECK(GetRealStatus)
    CHECK(GetIntegerStatus)
    CHECK(GetBooleanStatus)
    CHECK(GetStringStatus)
    };
    return sizeof f == 34 * sizeof(void *) ? 0 : 1;
}
