/*
 * The FMI-version-independent core of the Gantry-Tau FMUs: one instance struct holding every
 * variable's value and the model's state, the state machine both wrappers check on every
 * call, generic get/set by value reference (with causality, variability, finiteness and range
 * checks), the check of every output a model computes, and logging. config.h (generated from
 * the Python variable table) says which model this is.
 */
#ifndef FMU_CORE_H
#define FMU_CORE_H

#include <stddef.h>

#include "config.h"

typedef enum { FMU_OK = 0, FMU_WARNING = 1, FMU_DISCARD = 2, FMU_ERROR = 3, FMU_FATAL = 4 } fmu_status;

typedef enum {
    FMU_INSTANTIATED = 1,
    FMU_INITIALIZATION = 2,
    FMU_STEP_MODE = 4,
    FMU_TERMINATED = 8,
    FMU_FAILED = 16
} fmu_phase;

typedef enum { FMU_REAL = 0, FMU_INTEGER = 1, FMU_BOOLEAN = 2, FMU_STRING = 3 } fmu_type;
typedef enum { FMU_PARAMETER = 0, FMU_INPUT = 1, FMU_OUTPUT = 2 } fmu_causality;
typedef enum { FMU_FIXED = 0, FMU_TUNABLE = 1, FMU_DISCRETE = 2, FMU_CONTINUOUS = 3 } fmu_variability;

typedef struct {
    unsigned int value_reference;
    const char *name;
    fmu_type type;
    int index; /* into the instance's array of that type; -1: time */
    fmu_causality causality;
    fmu_variability variability;
    int bounded;      /* a Real or Integer parameter or input: a value set must lie in [min, max] */
    double min, max;
    const char *unit; /* "" for none */
} fmu_variable;

#define FMU_STRING_CAPACITY 256

typedef void (*fmu_logger)(void *environment, const char *instance_name, fmu_status status, const char *category,
                           const char *message);

typedef struct fmu_instance {
    fmu_phase phase;
    char name[128];
    char resource_directory[1024];
    fmu_logger log;
    void *log_environment;
    int logging_on;
    double time;
    double stop_time;
    int stop_time_defined;
    int initial_outputs_stale; /* in initialization mode: inputs or parameters changed since computed */
    size_t boolean_size;       /* how the wrapper's value arrays hold a Boolean: sizeof(int) or 1 (a C bool) */
    double reals[FMU_N_REALS + 1];
    int integers[FMU_N_INTEGERS + 1];
    int booleans[FMU_N_BOOLEANS + 1];
    char strings[FMU_N_STRINGS + 1][FMU_STRING_CAPACITY];
    model_state model;
} fmu_instance;

/* the model: fmu/c/controller.c or fmu/c/plant.c. model_initialize computes the outputs from
 * the parameters and inputs; in initialization mode it runs whenever an output is read after
 * a change (the FMI standard lets a master read calculated outputs there), and at its end.
 * The core has checked every parameter and input against its range when it was set; after
 * either function it checks every Real output finite (else the call fails with an error and
 * the outputs keep their previous values). */
void model_reset(fmu_instance *instance);
fmu_status model_initialize(fmu_instance *instance);
fmu_status model_do_step(fmu_instance *instance, double time, double step);

/* the core */
fmu_instance *fmu_instantiate(const char *name, const char *token, const char *resource_location, fmu_logger log,
                              void *log_environment, int logging_on, size_t boolean_size);
void fmu_free(fmu_instance *instance);
void fmu_log(const fmu_instance *instance, fmu_status status, const char *format, ...);
int fmu_allowed(fmu_instance *instance, const char *function, int phases);
fmu_status fmu_reset(fmu_instance *instance);
fmu_status fmu_setup(fmu_instance *instance, double start_time, int stop_time_defined, double stop_time);
fmu_status fmu_enter_initialization(fmu_instance *instance);
fmu_status fmu_exit_initialization(fmu_instance *instance);
fmu_status fmu_do_step(fmu_instance *instance, double time, double step);
fmu_status fmu_terminate(fmu_instance *instance);
/* Get and set by value reference, for both FMI versions: `function` names the FMI call in the
 * messages; values hold nvalues elements (FMI 2: nvalues = nvr) of double, int (Integer; FMI 3's
 * Int32 is the same), the instance's boolean_size (Boolean) or const char * (String). Each first
 * makes the one check of the arrays (fmu_check_arrays). A set checks every element before it
 * changes any: a refused set changes nothing. */
fmu_status fmu_check_arrays(fmu_instance *instance, const char *function, const unsigned int *vr, size_t nvr,
                            const void *values, size_t nvalues);
fmu_status fmu_get(fmu_instance *instance, const char *function, fmu_type type, const unsigned int *vr, size_t nvr,
                   void *values, size_t nvalues);
fmu_status fmu_set(fmu_instance *instance, const char *function, fmu_type type, const unsigned int *vr, size_t nvr,
                   const void *values, size_t nvalues);


/* FMU state (FMI 2 and 3 GetFMUstate and friends): a copy of everything an instance computes
 * with (phase, time, every variable, the model's state), not of who it is (name, resources,
 * logger), so a state restores into any instance of the same FMU. Serialized as a header (the
 * format, the FMU's token, the size) and the copy's bytes: only the same FMU binary reads it
 * back, and anything else is refused with a message. */
typedef struct fmu_state fmu_state;
fmu_status fmu_get_state(fmu_instance *instance, const char *function, fmu_state **state);
fmu_status fmu_set_state(fmu_instance *instance, const char *function, const fmu_state *state);
fmu_status fmu_free_state(fmu_instance *instance, const char *function, fmu_state **state);
fmu_status fmu_serialized_state_size(fmu_instance *instance, const char *function, const fmu_state *state,
                                     size_t *size);
fmu_status fmu_serialize_state(fmu_instance *instance, const char *function, const fmu_state *state,
                               unsigned char *bytes, size_t size);
fmu_status fmu_deserialize_state(fmu_instance *instance, const char *function, const unsigned char *bytes,
                                 size_t size, fmu_state **state);

#endif
