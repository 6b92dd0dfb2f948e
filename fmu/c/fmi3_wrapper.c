/* FMI 3.0 co-simulation interface over the FMU core (fmu_core.h). All 75 functions are
 * exported; those of Model Exchange, Scheduled Execution, clocks and FMU states return
 * fmi3Error with a logged message. */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_core.h"

#define PHASES_ANY (FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_STEP_MODE | FMU_TERMINATED | FMU_FAILED)
#define PHASES_SET (FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_STEP_MODE)
#define PHASES_GET (FMU_INITIALIZATION | FMU_STEP_MODE | FMU_TERMINATED | FMU_FAILED)

typedef struct {
    fmu_instance *core;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log;
} fmi3_component;

static void fmi3_logger_bridge(void *environment, const char *instance_name, fmu_status status, const char *category,
                               const char *message)
{
    const fmi3_component *component = (const fmi3_component *)environment;
    (void)instance_name;
    if (component != NULL && component->log != NULL) {
        component->log(component->environment, (fmi3Status)status, category, message);
    }
}

static fmu_instance *core_of(fmi3Instance instance)
{
    return instance == NULL ? NULL : ((fmi3_component *)instance)->core;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    fmu_instance *m = core_of(instance);
    (void)nCategories;
    (void)categories;
    if (!fmu_allowed(m, "fmi3SetDebugLogging", PHASES_ANY)) return fmi3Error;
    m->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    fmi3_component *component = (fmi3_component *)calloc(1, sizeof *component);
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    if (component == NULL) return NULL;
    component->environment = instanceEnvironment;
    component->log = logMessage;
    if (eventModeUsed) {
        fmi3_logger_bridge(component, instanceName, FMU_ERROR, "logStatusError",
                           FMU_MODEL_NAME " has no event mode (hasEventMode = false)");
        free(component);
        return NULL;
    }
    component->core = fmu_instantiate(instanceName, instantiationToken, resourcePath, fmi3_logger_bridge, component,
                                      loggingOn, sizeof(fmi3Boolean));
    if (component->core == NULL) {
        free(component);
        return NULL;
    }
    return component;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    if (instance == NULL) return;
    fmu_free(core_of(instance));
    free(instance);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    fmu_instance *m = core_of(instance);
    fmu_status status;
    (void)toleranceDefined;
    (void)tolerance;
    if (!fmu_allowed(m, "fmi3EnterInitializationMode", FMU_INSTANTIATED)) return fmi3Error;
    status = fmu_setup(m, startTime, stopTimeDefined, stopTime);
    if (status >= FMU_ERROR) return (fmi3Status)status;
    return (fmi3Status)fmu_enter_initialization(m);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    fmu_instance *m = core_of(instance);
    if (!fmu_allowed(m, "fmi3ExitInitializationMode", FMU_INITIALIZATION)) return fmi3Error;
    return (fmi3Status)fmu_exit_initialization(m);
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    fmu_instance *m = core_of(instance);
    if (!fmu_allowed(m, "fmi3Terminate", FMU_INITIALIZATION | FMU_STEP_MODE | FMU_FAILED)) return fmi3Error;
    return (fmi3Status)fmu_terminate(m);
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    fmu_instance *m = core_of(instance);
    if (!fmu_allowed(m, "fmi3Reset", PHASES_ANY)) return fmi3Error;
    return (fmi3Status)fmu_reset(m);
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    fmu_instance *m = core_of(instance);
    fmu_status status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!fmu_allowed(m, "fmi3DoStep", FMU_STEP_MODE)) return fmi3Error;
    status = fmu_do_step(m, currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded != NULL) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation != NULL) *terminateSimulation = fmi3False;
#ifdef FMU_MODEL_TERMINATES
    if (terminateSimulation != NULL && m->model.terminate_simulation) *terminateSimulation = fmi3True;
#endif
    if (earlyReturn != NULL) *earlyReturn = fmi3False;
    if (lastSuccessfulTime != NULL) *lastSuccessfulTime = m->time;
    return (fmi3Status)status;
}

/* Every get and set goes straight to the core, which makes the one check of the arrays (not NULL,
 * one value per value reference: every variable is a scalar) and logs why it fails. The core
 * reads and writes Int32 as int and Boolean as one byte (a C bool, read as unsigned char so that
 * any byte is a valid input). */
typedef char fmi3_int32_is_int[sizeof(fmi3Int32) == sizeof(int) ? 1 : -1];
typedef char fmi3_boolean_is_a_byte[sizeof(fmi3Boolean) == 1 ? 1 : -1];

#define FMI3_GET(function, kind, ctype)                                                                        \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, \
                        ctype values[], size_t nValues)                                                         \
    {                                                                                                           \
        fmu_instance *m = core_of(instance);                                                                    \
        if (!fmu_allowed(m, #function, PHASES_GET)) return fmi3Error;                                          \
        return (fmi3Status)fmu_get(m, #function, kind, valueReferences, nValueReferences, values, nValues);     \
    }
#define FMI3_SET(function, kind, ctype)                                                                        \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, \
                        const ctype values[], size_t nValues)                                                   \
    {                                                                                                           \
        fmu_instance *m = core_of(instance);                                                                    \
        if (!fmu_allowed(m, #function, PHASES_SET)) return fmi3Error;                                          \
        return (fmi3Status)fmu_set(m, #function, kind, valueReferences, nValueReferences, values, nValues);     \
    }

FMI3_GET(fmi3GetFloat64, FMU_REAL, fmi3Float64)
FMI3_GET(fmi3GetInt32, FMU_INTEGER, fmi3Int32)
FMI3_GET(fmi3GetBoolean, FMU_BOOLEAN, fmi3Boolean)
FMI3_GET(fmi3GetString, FMU_STRING, fmi3String)
FMI3_SET(fmi3SetFloat64, FMU_REAL, fmi3Float64)
FMI3_SET(fmi3SetInt32, FMU_INTEGER, fmi3Int32)
FMI3_SET(fmi3SetBoolean, FMU_BOOLEAN, fmi3Boolean)
FMI3_SET(fmi3SetString, FMU_STRING, fmi3String)

/* ---------------------------------------------------------------- not supported */

static fmi3Status unsupported(fmi3Instance instance, const char *function)
{
    fmu_log(core_of(instance), FMU_ERROR, "%s is not supported by " FMU_MODEL_NAME, function);
    return fmi3Error;
}

/* Their parameters are the standard's and go unused. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    if (logMessage != NULL) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                                       FMU_MODEL_NAME " supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    if (logMessage != NULL) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                                       FMU_MODEL_NAME " supports co-simulation only");
    return NULL;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return unsupported(instance, "fmi3EnterEventMode"); }
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { return unsupported(instance, "fmi3EnterStepMode"); }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterConfigurationMode");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3ExitConfigurationMode");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EvaluateDiscreteStates");
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterContinuousTimeMode");
}

#define UNSUPPORTED_VALUES(name, type)                                                                            \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,    \
                    type values[], size_t nValues)                                                                \
    {                                                                                                             \
        return unsupported(instance, #name " (no variable of this type)");                                       \
    }

UNSUPPORTED_VALUES(fmi3GetFloat32, fmi3Float32)
UNSUPPORTED_VALUES(fmi3GetInt8, fmi3Int8)
UNSUPPORTED_VALUES(fmi3GetUInt8, fmi3UInt8)
UNSUPPORTED_VALUES(fmi3GetInt16, fmi3Int16)
UNSUPPORTED_VALUES(fmi3GetUInt16, fmi3UInt16)
UNSUPPORTED_VALUES(fmi3GetUInt32, fmi3UInt32)
UNSUPPORTED_VALUES(fmi3GetInt64, fmi3Int64)
UNSUPPORTED_VALUES(fmi3GetUInt64, fmi3UInt64)
UNSUPPORTED_VALUES(fmi3SetFloat32, const fmi3Float32)
UNSUPPORTED_VALUES(fmi3SetInt8, const fmi3Int8)
UNSUPPORTED_VALUES(fmi3SetUInt8, const fmi3UInt8)
UNSUPPORTED_VALUES(fmi3SetInt16, const fmi3Int16)
UNSUPPORTED_VALUES(fmi3SetUInt16, const fmi3UInt16)
UNSUPPORTED_VALUES(fmi3SetUInt32, const fmi3UInt32)
UNSUPPORTED_VALUES(fmi3SetInt64, const fmi3Int64)
UNSUPPORTED_VALUES(fmi3SetUInt64, const fmi3UInt64)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues)
{
    return unsupported(instance, "fmi3GetBinary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues)
{
    return unsupported(instance, "fmi3SetBinary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[])
{
    return unsupported(instance, "fmi3GetClock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[])
{
    return unsupported(instance, "fmi3SetClock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    return unsupported(instance, "fmi3GetVariableDependencies");
}

/* FMU state: fmu_core.c's copy of the instance (fmi3FMUState is a fmu_state *) */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return (fmi3Status)fmu_get_state(core_of(instance), "fmi3GetFMUState", (fmu_state **)FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    return (fmi3Status)fmu_set_state(core_of(instance), "fmi3SetFMUState", (const fmu_state *)FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return (fmi3Status)fmu_free_state(core_of(instance), "fmi3FreeFMUState", (fmu_state **)FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    return (fmi3Status)fmu_serialized_state_size(core_of(instance), "fmi3SerializedFMUStateSize",
                                                 (const fmu_state *)FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size)
{
    return (fmi3Status)fmu_serialize_state(core_of(instance), "fmi3SerializeFMUState", (const fmu_state *)FMUState,
                                           (unsigned char *)serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    return (fmi3Status)fmu_deserialize_state(core_of(instance), "fmi3DeserializeFMUState",
                                             (const unsigned char *)serializedState, size, (fmu_state **)FMUState);
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    return unsupported(instance, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    return unsupported(instance, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{
    return unsupported(instance, "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[])
{
    return unsupported(instance, "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    return unsupported(instance, "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    return unsupported(instance, "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    return unsupported(instance, "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3SetShiftFraction");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    return unsupported(instance, "fmi3UpdateDiscreteStates");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    return unsupported(instance, "fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) { return unsupported(instance, "fmi3SetTime"); }

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    return unsupported(instance, "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    return unsupported(instance, "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    return unsupported(instance, "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    return unsupported(instance, "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates)
{
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    return unsupported(instance, "fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    return unsupported(instance, "fmi3GetNumberOfContinuousStates");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues)
{
    return unsupported(instance, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    return unsupported(instance, "fmi3ActivateModelPartition");
}

#pragma GCC diagnostic pop
