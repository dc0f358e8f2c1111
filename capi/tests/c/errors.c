/*
 * errors.c: the error paths of libascent as a C program meets them (scripts/ci-c.sh runs it,
 * and under Valgrind): a NULL pointer, a wrong size, an unknown model name and a bad safetensors
 * file each give their status and a message naming what is wrong, never a crash.
 * Usage: errors BAD_FILE (a file that is not safetensors)
 */
#include <ascent.h>

#include <stdio.h>
#include <string.h>

static int failures = 0;

/* The call gave `want`, and the last error holds `words`. */
static void expect(AscentStatus got, AscentStatus want, const char *words, const char *what) {
    const char *msg = ascent_last_error();
    int ok = got == want && strstr(msg, words) != NULL;
    printf("%s %s: %s: %s\n", ok ? "ok  " : "FAIL", what, ascent_status_name(got), msg);
    failures += !ok;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: errors BAD_FILE\n");
        return 2;
    }
    AscentModel *m = NULL;
    expect(ascent_model_embedded(NULL, &m), ASCENT_STATUS_NULL_POINTER, "`name` is NULL",
           "a NULL name");
    expect(ascent_model_embedded("h99-k5", &m), ASCENT_STATUS_UNKNOWN_MODEL, "h11-k5",
           "an unknown model name");
    expect(ascent_model_load(argv[1], &m), ASCENT_STATUS_WEIGHTS, argv[1],
           "a bad safetensors file");
    expect(ascent_model_load("/nonexistent/w.safetensors", &m), ASCENT_STATUS_IO, "w.safetensors",
           "a missing file");
    static const unsigned char junk[] = "not safetensors";
    expect(ascent_model_from_memory(junk, sizeof junk, &m), ASCENT_STATUS_WEIGHTS,
           "not a safetensors file", "bad safetensors bytes");
    if (m != NULL) {
        printf("FAIL a failed call left a model\n");
        failures++;
    }

    if (ascent_model_embedded("h11-k5", &m) != ASCENT_STATUS_OK) {
        printf("FAIL h11-k5: %s\n", ascent_last_error());
        return 1;
    }
    AscentPredictor *p = NULL;
    if (ascent_predictor_new(m, ASCENT_BACKEND_CPU, 1, &p) != ASCENT_STATUS_OK) {
        printf("FAIL predictor: %s\n", ascent_last_error());
        return 1;
    }
    float h[2 * 11 * 3] = {0}, points[2 * 5 * 12 * 3], probs[2 * 5];
    expect(ascent_predict(p, h, 65, 2, points, 360, probs, 10), ASCENT_STATUS_SIZE,
           "`histories_len` is 65", "a wrong size");
    expect(ascent_predict(p, NULL, 66, 2, points, 360, probs, 10), ASCENT_STATUS_NULL_POINTER,
           "`histories` is NULL", "a NULL buffer");
    expect(ascent_predict(NULL, h, 66, 2, points, 360, probs, 10), ASCENT_STATUS_NULL_POINTER,
           "`predictor` is NULL", "a NULL predictor");
    AscentPredictor *other = p;
    expect(ascent_predictor_new(m, 7, 0, &other), ASCENT_STATUS_ARGUMENT, "`backend` is 7",
           "an unknown backend");
    if (other != NULL) {
        printf("FAIL a failed ascent_predictor_new left its out pointer set\n");
        failures++;
    }
    AscentSessionOptions o;
    ascent_session_options_default(&o);
    o.every_s = 0;
    AscentSession *s = NULL;
    expect(ascent_session_new(m, NULL, &o, &s), ASCENT_STATUS_CONFIG, "`options->every_s`",
           "an update interval of 0");
    expect(ascent_session_step(s, NULL), ASCENT_STATUS_NULL_POINTER, "`session` is NULL",
           "a step of no session");
    expect(ascent_predict(p, h, 66, 2, points, 360, probs, 10), ASCENT_STATUS_OK, "",
           "a good call after them");
    ascent_predictor_free(p);
    ascent_model_free(m);
    printf("%d failed\n", failures);
    return failures != 0;
}
