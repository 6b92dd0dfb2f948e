/* FMI 2.0 co-simulation interface over the FMU core (fmu_core.h); every call checks that it is
 * legal in the instance's state and logs why when it is not. */
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_core.h"

#define PHASES_ANY (FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_STEP_MODE | FMU_TERMINATED | FMU_FAILED)
#define PHASES_SET (FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_STEP_MODE)
#define PHASES_GET (FMU_INITIALIZATION | FMU_STEP_MODE | FMU_TERMINATED | FMU_FAILED)

typedef struct {
    fmu_instance *core;
    const fmi2CallbackFunctions *callbacks;
} fmi2_component;

static void fmi2_logger_bridge(void *environment, const char *instance_name, fmu_status status, const char *category,
                               const char *message)
{
    /* the FMI 2 logger formats like printf: the message goes as the format, its '%' doubled */
    const fmi2CallbackFunctions *callbacks = (const fmi2CallbackFunctions *)environment;
    char escaped[2048];
    size_t n = 0;
    if (callbacks == NULL || callbacks->logger == NULL) return;
    for (; *message != '\0' && n + 2 < sizeof escaped; ++message) {
        if (*message == '%') escaped[n++] = '%';
        escaped[n++] = *message;
    }
    escaped[n] = '\0';
    callbacks->logger(callbacks->componentEnvironment, instance_name, (fmi2Status)status, category, escaped);
}

static fmu_instance *core_of(fmi2Component c)
{
    return c == NULL ? NULL : ((fmi2_component *)c)->core;
}

/* "file:///a/b" or "file:/a/b" (with %xx escapes) -> "/a/b" */
static void resource_path(const char *uri, char *path, size_t capacity)
{
    size_t n = 0;
    const char *p = uri;
    path[0] = '\0';
    if (uri == NULL) return;
    if (strncmp(p, "file://localhost/", 17) == 0) p += 16;
    else if (strncmp(p, "file:///", 8) == 0) p += 7;
    else if (strncmp(p, "file:/", 6) == 0) p += 5;
    while (*p != '\0' && n + 1 < capacity) {
        if (p[0] == '%' && p[1] != '\0' && p[2] != '\0') {
            char hex[3] = { p[1], p[2], '\0' };
            path[n++] = (char)strtol(hex, NULL, 16);
            p += 3;
        } else {
            path[n++] = *p++;
        }
    }
    path[n] = '\0';
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[])
{
    fmu_instance *m = core_of(c);
    (void)nCategories;
    (void)categories;
    if (!fmu_allowed(m, "fmi2SetDebugLogging", PHASES_ANY)) return fmi2Error;
    m->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    fmi2_component *component;
    char resources[1024];
    (void)visible;
    if (fmuType != fmi2CoSimulation) {
        fmi2_logger_bridge((void *)functions, instanceName, FMU_ERROR, "logStatusError",
                           FMU_MODEL_NAME " supports co-simulation only");
        return NULL;
    }
    component = (fmi2_component *)calloc(1, sizeof *component);
    if (component == NULL) return NULL;
    resource_path(fmuResourceLocation, resources, sizeof resources);
    component->callbacks = functions;
    component->core = fmu_instantiate(instanceName, fmuGUID, resources, fmi2_logger_bridge, (void *)functions,
                                      loggingOn, sizeof(fmi2Boolean));
    if (component->core == NULL) {
        free(component);
        return NULL;
    }
    return component;
}

void fmi2FreeInstance(fmi2Component c)
{
    if (c == NULL) return;
    fmu_free(core_of(c));
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    fmu_instance *m = core_of(c);
    (void)toleranceDefined;
    (void)tolerance;
    if (!fmu_allowed(m, "fmi2SetupExperiment", FMU_INSTANTIATED)) return fmi2Error;
    return (fmi2Status)fmu_setup(m, startTime, stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    fmu_instance *m = core_of(c);
    if (!fmu_allowed(m, "fmi2EnterInitializationMode", FMU_INSTANTIATED)) return fmi2Error;
    return (fmi2Status)fmu_enter_initialization(m);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    fmu_instance *m = core_of(c);
    if (!fmu_allowed(m, "fmi2ExitInitializationMode", FMU_INITIALIZATION)) return fmi2Error;
    return (fmi2Status)fmu_exit_initialization(m);
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    fmu_instance *m = core_of(c);
    if (!fmu_allowed(m, "fmi2Terminate", FMU_INITIALIZATION | FMU_STEP_MODE | FMU_FAILED)) return fmi2Error;
    return (fmi2Status)fmu_terminate(m);
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fmu_instance *m = core_of(c);
    if (!fmu_allowed(m, "fmi2Reset", PHASES_ANY)) return fmi2Error;
    return (fmi2Status)fmu_reset(m);
}

#define FMI2_GET(function, kind, ctype)                                                          \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, ctype value[]) \
    {                                                                                             \
        fmu_instance *m = core_of(c);                                                             \
        if (!fmu_allowed(m, #function, PHASES_GET)) return fmi2Error;                            \
        return (fmi2Status)fmu_get(m, #function, kind, vr, nvr, value, nvr);                      \
    }
#define FMI2_SET(function, kind, ctype)                                                                \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const ctype value[]) \
    {                                                                                                   \
        fmu_instance *m = core_of(c);                                                                   \
        if (!fmu_allowed(m, #function, PHASES_SET)) return fmi2Error;                                  \
        return (fmi2Status)fmu_set(m, #function, kind, vr, nvr, value, nvr);                            \
    }

FMI2_GET(fmi2GetReal, FMU_REAL, fmi2Real)
FMI2_GET(fmi2GetInteger, FMU_INTEGER, fmi2Integer)
FMI2_GET(fmi2GetBoolean, FMU_BOOLEAN, fmi2Boolean)
FMI2_GET(fmi2GetString, FMU_STRING, fmi2String)
FMI2_SET(fmi2SetReal, FMU_REAL, fmi2Real)
FMI2_SET(fmi2SetInteger, FMU_INTEGER, fmi2Integer)
FMI2_SET(fmi2SetBoolean, FMU_BOOLEAN, fmi2Boolean)
FMI2_SET(fmi2SetString, FMU_STRING, fmi2String)

static fmi2Status unsupported(fmi2Component c, const char *function)
{
    fmu_log(core_of(c), FMU_ERROR, "%s is not supported by " FMU_MODEL_NAME, function);
    return fmi2Error;
}

/* FMU state: fmu_core.c's copy of the instance (fmi2FMUstate is a fmu_state *) */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    return (fmi2Status)fmu_get_state(core_of(c), "fmi2GetFMUstate", (fmu_state **)state);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    return (fmi2Status)fmu_set_state(core_of(c), "fmi2SetFMUstate", (const fmu_state *)state);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    return (fmi2Status)fmu_free_state(core_of(c), "fmi2FreeFMUstate", (fmu_state **)state);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    return (fmi2Status)fmu_serialized_state_size(core_of(c), "fmi2SerializedFMUstateSize", (const fmu_state *)state,
                                                 size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    return (fmi2Status)fmu_serialize_state(core_of(c), "fmi2SerializeFMUstate", (const fmu_state *)state,
                                           (unsigned char *)bytes, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    return (fmi2Status)fmu_deserialize_state(core_of(c), "fmi2DeSerializeFMUstate", (const unsigned char *)bytes, size,
                                             (fmu_state **)state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[], size_t nUnknown,
                                        const fmi2ValueReference known[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    (void)unknown;
    (void)nUnknown;
    (void)known;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmu_instance *m = core_of(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!fmu_allowed(m, "fmi2DoStep", FMU_STEP_MODE)) return fmi2Error;
    return (fmi2Status)fmu_do_step(m, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return unsupported(c, "fmi2CancelStep");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    fmu_instance *m = core_of(c);
    if (s == fmi2LastSuccessfulTime && m != NULL) {
        if (value == NULL) {
            fmu_log(m, FMU_ERROR, "fmi2GetRealStatus: null value pointer");
            return fmi2Error;
        }
        *value = m->time;
        return fmi2OK;
    }
    return unsupported(c, "fmi2GetRealStatus");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
#ifdef FMU_MODEL_TERMINATES
    fmu_instance *m = core_of(c);
    if (s == fmi2Terminated && m != NULL) {
        if (value == NULL) {
            fmu_log(m, FMU_ERROR, "fmi2GetBooleanStatus: null value pointer");
            return fmi2Error;
        }
        *value = m->model.terminate_simulation ? fmi2True : fmi2False;
        return fmi2OK;
    }
#endif
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetBooleanStatus");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetStringStatus");
}
