/*
 * baseline_vanderpol.c: a minimal hand-coded FMI 2.0 co-simulation FMU in C,
 * the yardstick of the `instantiate` bench (fmu-benches/benches/instantiate.rs).
 *
 * Why it exists: the budget for the Rust FMUs' fmi2Instantiate +
 * fmi2FreeInstance is stated relative to what a hand-written C FMU such as
 * the FMI project's Reference FMUs' VanDerPol costs for the same pair on the
 * same machine in the same run. That binary is not available to the build
 * (and third-party code is not committed here), so this file reproduces the
 * work such an FMU does at instantiation, written from the FMI 2.0 standard:
 *
 *   - check the arguments (instance name, fmuType = fmi2CoSimulation, GUID
 *     compared with strcmp against a constant), logging a refusal through the
 *     importer's logger when one is given;
 *   - allocate one zeroed instance struct holding the model state and a copy
 *     of the callback functions (the importer's allocateMemory when it gives
 *     one, else calloc);
 *   - copy the instance name with the same allocator;
 *   - set the start values and return the instance.
 *
 * fmi2FreeInstance frees the name and the struct with the matching function.
 * The model is the two-state Van der Pol oscillator
 *     x0' = x1,  x1' = mu (1 - x0^2) x1 - x0,
 * stepped by fmi2DoStep with forward Euler sub-steps, and fmi2GetReal reads
 * x0, x1 and mu (value references 0, 1, 2) so the bench can check that the
 * baseline really is a working FMU. Nothing else is exported: no importer
 * loads this file as an FMU, it is compiled by fmu-benches/build.rs into a
 * shared library in cargo's OUT_DIR for the bench alone. No state machine,
 * no modelDescription.xml.
 */

#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* ---- the FMI 2.0 types this file needs (fmi2TypesPlatform.h and
 * fmi2FunctionTypes.h of the standard, written out here) ---- */

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef const char *fmi2String;
typedef int fmi2Boolean;
typedef double fmi2Real;
typedef unsigned int fmi2ValueReference;

typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;

typedef enum {
    fmi2OK,
    fmi2Warning,
    fmi2Discard,
    fmi2Error,
    fmi2Fatal,
    fmi2Pending
} fmi2Status;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment componentEnvironment,
                                   fmi2String instanceName, fmi2Status status,
                                   fmi2String category, fmi2String message, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t nobj, size_t size);
typedef void (*fmi2CallbackFreeMemory)(void *obj);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment componentEnvironment,
                                 fmi2Status status);

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define FMI2_EXPORT __attribute__((visibility("default")))

/* ---- the model ---- */

/* The GUID this baseline accepts (the bench passes it). */
static const char BASELINE_GUID[] = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

/* Forward Euler sub-step, s. */
#define EULER_STEP 1e-3

enum { VR_X0 = 0, VR_X1 = 1, VR_MU = 2 };

typedef struct {
    fmi2CallbackFunctions functions; /* copied: the importer's struct may not outlive the call */
    char *instance_name;
    fmi2Real time;
    fmi2Real x0;
    fmi2Real x1;
    fmi2Real mu;
} Instance;

static void log_error(const fmi2CallbackFunctions *functions, fmi2String name,
                      fmi2String message) {
    if (functions != NULL && functions->logger != NULL) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          message);
    }
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation; /* no resources */
    (void)visible;
    (void)loggingOn; /* only errors are logged, and those always */

    if (instanceName == NULL || instanceName[0] == '\0') {
        log_error(functions, "?", "fmi2Instantiate: missing instanceName");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        log_error(functions, instanceName, "fmi2Instantiate: only fmi2CoSimulation is supported");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, BASELINE_GUID) != 0) {
        log_error(functions, instanceName, "fmi2Instantiate: wrong GUID");
        return NULL;
    }

    /* The host's allocator when it provides both halves, else the C library's. */
    int host = functions != NULL && functions->allocateMemory != NULL &&
               functions->freeMemory != NULL;
    fmi2CallbackAllocateMemory allocate = host ? functions->allocateMemory : calloc;
    fmi2CallbackFreeMemory release = host ? functions->freeMemory : free;

    Instance *instance = allocate(1, sizeof(Instance));
    if (instance == NULL) {
        log_error(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    size_t length = strlen(instanceName) + 1;
    instance->instance_name = allocate(length, 1);
    if (instance->instance_name == NULL) {
        release(instance);
        log_error(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    memcpy(instance->instance_name, instanceName, length);

    if (functions != NULL) {
        instance->functions = *functions;
    }
    /* Whichever allocator was used is the one fmi2FreeInstance calls. */
    instance->functions.allocateMemory = allocate;
    instance->functions.freeMemory = release;

    instance->time = 0.0;
    instance->x0 = 2.0;
    instance->x1 = 0.0;
    instance->mu = 1.0;
    return instance;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
    Instance *instance = c;
    if (instance == NULL) {
        return;
    }
    fmi2CallbackFreeMemory release = instance->functions.freeMemory;
    release(instance->instance_name);
    release(instance);
}

FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *instance = c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (instance == NULL || !(communicationStepSize > 0.0)) {
        return fmi2Error;
    }
    /* Whole sub-steps of at most EULER_STEP that end exactly on the
     * communication point. */
    size_t n = (size_t)(communicationStepSize / EULER_STEP);
    if ((fmi2Real)n * EULER_STEP < communicationStepSize) {
        n += 1;
    }
    fmi2Real h = communicationStepSize / (fmi2Real)n;
    for (size_t k = 0; k < n; k++) {
        fmi2Real dx0 = instance->x1;
        fmi2Real dx1 = instance->mu * (1.0 - instance->x0 * instance->x0) * instance->x1 -
                       instance->x0;
        instance->x0 += h * dx0;
        instance->x1 += h * dx1;
    }
    instance->time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   fmi2Real value[]) {
    Instance *instance = c;
    if (instance == NULL || (nvr > 0 && (vr == NULL || value == NULL))) {
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_X0:
            value[i] = instance->x0;
            break;
        case VR_X1:
            value[i] = instance->x1;
            break;
        case VR_MU:
            value[i] = instance->mu;
            break;
        default:
            log_error(&instance->functions, instance->instance_name,
                      "fmi2GetReal: unknown value reference");
            return fmi2Error;
        }
    }
    return fmi2OK;
}
