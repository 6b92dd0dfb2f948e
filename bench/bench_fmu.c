/* make bench: one controller doStep (planner, tracking IK, J5x5 feed-forward, P loop) through
 * the FMI 2 interface, compiled from the controller FMU's own sources. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>

#include "bench_timing.h"
#include "fmi2Functions.h"

#define REPEATS 21
#define STEPS 20000

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    (void)category;
    printf("%s [%d]: %s\n", name, (int)status, message);
}

int main(int argc, char **argv)
{
    static const fmi2CallbackFunctions callbacks = { logger, NULL, NULL, NULL, NULL };
    char uri[2048];
    double samples[REPEATS];
    int r;
    if (argc < 3) {
        fprintf(stderr, "usage: bench_fmu RESOURCE_DIR GUID\n");
        return 2;
    }
    snprintf(uri, sizeof uri, "file://%s", argv[1]);
    for (r = 0; r < REPEATS; ++r) {
        fmi2ValueReference q_meas[5], q_ref[5];
        double q[5];
        double t = 0.0, start;
        int k;
        fmi2Component c = fmi2Instantiate("bench", fmi2CoSimulation, argv[2], uri, &callbacks, fmi2False, fmi2False);
        if (c == NULL) return 1;
        /* value references from config.h's order: q_meas and q_ref are looked up by the script */
        for (k = 0; k < 5; ++k) {
            q_meas[k] = (fmi2ValueReference)atoi(argv[3 + k]);
            q_ref[k] = (fmi2ValueReference)atoi(argv[8 + k]);
        }
        fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        start = now_ns();
        for (k = 0; k < STEPS; ++k) {
            fmi2GetReal(c, q_ref, 5, q);
            fmi2SetReal(c, q_meas, 5, q);
            if (fmi2DoStep(c, t, 0.001, fmi2True) != fmi2OK) return 1;
            t += 0.001;
        }
        samples[r] = (now_ns() - start) / STEPS;
        fmi2FreeInstance(c);
    }
    qsort(samples, REPEATS, sizeof(double), compare);
    printf("controller FMU (FMI 2): set q_meas + doStep + get, %d steps of 1 ms on the SHORT PATH: "
           "median %.0f ns, best %.0f ns per step (%d repeats)\n", STEPS, samples[REPEATS / 2], samples[0], REPEATS);
    return 0;
}
