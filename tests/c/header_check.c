/*
 * Compiles only if every fmi2* declaration of the generated wormgear.h agrees with the
 * official FMI 2.0 headers shipped with fmpy (fmpy/c-code): the official header is
 * included first, so a differing prototype is a "conflicting types" error, and each
 * function is also assigned to a pointer of the official function type.
 * Build: cc -std=c11 -Wall -Wextra -Werror -I<fmpy>/c-code -Iinclude -c header_check.c
 */
#include "fmi2Functions.h"
#include "wormgear.h"

/* The 34 functions of FMI 2.0 Co-Simulation, named once. */
#define FMI2_CS_FUNCTIONS(X) \
    X(GetTypesPlatform) \
    X(GetVersion) \
    X(SetDebugLogging) \
    X(Instantiate) \
    X(FreeInstance) \
    X(SetupExperiment) \
    X(EnterInitializationMode) \
    X(ExitInitializationMode) \
    X(Terminate) \
    X(Reset) \
    X(GetReal) \
    X(GetInteger) \
    X(GetBoolean) \
    X(GetString) \
    X(SetReal) \
    X(SetInteger) \
    X(SetBoolean) \
    X(SetString) \
    X(GetFMUstate) \
    X(SetFMUstate) \
    X(FreeFMUstate) \
    X(SerializedFMUstateSize) \
    X(SerializeFMUstate) \
    X(DeSerializeFMUstate) \
    X(GetDirectionalDerivative) \
    X(SetRealInputDerivatives) \
    X(GetRealOutputDerivatives) \
    X(DoStep) \
    X(CancelStep) \
    X(GetStatus) \
    X(GetRealStatus) \
    X(GetIntegerStatus) \
    X(GetBooleanStatus) \
    X(GetStringStatus)

#define AS_MEMBER(name) fmi2##name##TYPE *name;
#define AS_VALUE(name) fmi2##name,

struct all_fmi2_functions {
    FMI2_CS_FUNCTIONS(AS_MEMBER)
};

int wormgear_header_check(void);
int wormgear_header_check(void) {
    const struct all_fmi2_functions f = {FMI2_CS_FUNCTIONS(AS_VALUE)};
    return sizeof f == 34 * sizeof(void *) ? 0 : 1;
}
