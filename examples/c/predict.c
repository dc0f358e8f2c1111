/*
 * predict.c: the forecasts of every aircraft of a TrajAir scene file at its last frame, with
 * libascent (docs/C.md). Prints the JSON of `ascent predict --backend cpu --format json`: the
 * frame, and per aircraft its position and its modes, most probable first, each with its
 * points [t_s, x_km, y_km, z_km]. scripts/ci-c.sh compares the two.
 *
 *   cc -std=c11 -Wall -Wextra -Werror predict.c $(pkg-config --cflags --libs ascent) -o predict
 *   ./predict examples/kbtp-sample.txt [MODEL [THREADS]]
 *
 * MODEL is an embedded model's name (default h11-k5); THREADS the CPU backend's worker threads
 * (default 0: every core).
 * The scene file: whitespace-separated `Frame ID x y z [Headwind Crosswind]`, km in the
 * model's scene frame, one frame per second; a header line and `#` comments are skipped. An
 * aircraft is forecast when it has every one of the model's history points up to the last frame.
 */
#include <ascent.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    long frame;
    char id[32];
    double x, y, z;
} Row;

typedef struct {
    Row *rows;
    size_t len, cap;
} Rows;

static int fail(const char *what, AscentStatus s) {
    fprintf(stderr, "predict: %s: %s (%s)\n", what, ascent_last_error(), ascent_status_name(s));
    return 1;
}

/* Reads the rows of `path`; 0 on success. */
static int read_rows(const char *path, Rows *out) {
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        perror(path);
        return 1;
    }
    char line[512];
    size_t number = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        number++;
        Row r;
        if (line[0] == '#' || line[strspn(line, " \t\r\n")] == '\0') {
            continue;
        }
        if (sscanf(line, "%ld %31s %lf %lf %lf", &r.frame, r.id, &r.x, &r.y, &r.z) != 5) {
            if (number == 1) {
                continue; /* a header line */
            }
            fprintf(stderr, "%s:%zu: not `Frame ID x y z`\n", path, number);
            fclose(f);
            return 1;
        }
        if (out->len == out->cap) {
            size_t cap = out->cap ? 2 * out->cap : 256;
            Row *grown = realloc(out->rows, cap * sizeof *grown);
            if (grown == NULL) {
                fclose(f);
                return 1;
            }
            out->rows = grown;
            out->cap = cap;
        }
        out->rows[out->len++] = r;
    }
    fclose(f);
    return 0;
}

static int by_id(const void *a, const void *b) {
    return strcmp(((const Row *)a)->id, ((const Row *)b)->id);
}

/* The row of `id` at `frame` among rows sorted by id, or NULL. */
static const Row *find(const Row *rows, size_t lo, size_t hi, long frame) {
    for (size_t i = lo; i < hi; i++) {
        if (rows[i].frame == frame) {
            return &rows[i];
        }
    }
    return NULL;
}

int main(int argc, char **argv) {
    if (argc < 2 || argc > 4) {
        fprintf(stderr, "usage: predict SCENE_FILE [MODEL [THREADS]]\n");
        return 2;
    }
    const char *name = argc >= 3 ? argv[2] : "h11-k5";
    unsigned threads = argc == 4 ? (unsigned)strtoul(argv[3], NULL, 10) : 0;
    int rc = 1;
    Rows rows = {NULL, 0, 0};
    AscentModel *model = NULL;
    AscentPredictor *predictor = NULL;
    float *histories = NULL, *points = NULL, *probabilities = NULL;
    size_t *first = NULL;
    AscentStatus s;

    if ((s = ascent_model_embedded(name, &model)) != ASCENT_STATUS_OK) {
        rc = fail("model", s);
        goto done;
    }
    AscentModelConfig c;
    if ((s = ascent_model_config(model, &c)) != ASCENT_STATUS_OK) {
        rc = fail("config", s);
        goto done;
    }
    if ((s = ascent_predictor_new(model, ASCENT_BACKEND_CPU, threads, &predictor)) != ASCENT_STATUS_OK) {
        rc = fail("predictor", s);
        goto done;
    }
    if (read_rows(argv[1], &rows) != 0) {
        goto done;
    }
    if (rows.len == 0) {
        fprintf(stderr, "%s: no data rows\n", argv[1]);
        goto done;
    }
    /* Grouped by id (qsort is not stable, but an aircraft's frames are looked up, not walked). */
    qsort(rows.rows, rows.len, sizeof *rows.rows, by_id);
    long last = rows.rows[0].frame;
    for (size_t i = 0; i < rows.len; i++) {
        last = rows.rows[i].frame > last ? rows.rows[i].frame : last;
    }
    long step = (long)(c.hist_dt_s + 0.5);

    /* Each aircraft with every history point: its histories, oldest first. */
    size_t t = c.hist_len, k = c.modes, fl = c.fut_len, batch = 0, cap = 0;
    for (size_t lo = 0, hi; lo < rows.len; lo = hi) {
        for (hi = lo; hi < rows.len && strcmp(rows.rows[hi].id, rows.rows[lo].id) == 0; hi++) {
        }
        float h[3 * 1024];
        size_t have = 0;
        for (size_t i = 0; i < t && t <= 1024; i++) {
            const Row *r = find(rows.rows, lo, hi, last - step * (long)(t - 1 - i));
            if (r == NULL) {
                break;
            }
            h[3 * i] = (float)r->x;
            h[3 * i + 1] = (float)r->y;
            h[3 * i + 2] = (float)r->z;
            have++;
        }
        if (have != t) {
            continue;
        }
        if (batch == cap) {
            cap = cap ? 2 * cap : 16;
            float *grown = realloc(histories, cap * t * 3 * sizeof *grown);
            size_t *firsts = realloc(first, cap * sizeof *firsts);
            if (grown != NULL) {
                histories = grown;
            }
            if (firsts != NULL) {
                first = firsts;
            }
            if (grown == NULL || firsts == NULL || cap > ASCENT_MAX_BATCH) {
                fprintf(stderr, "predict: too many aircraft\n");
                goto done;
            }
        }
        memcpy(histories + batch * t * 3, h, t * 3 * sizeof *h);
        first[batch++] = lo;
    }

    points = malloc((batch ? batch : 1) * k * fl * 3 * sizeof *points);
    probabilities = malloc((batch ? batch : 1) * k * sizeof *probabilities);
    if (points == NULL || probabilities == NULL) {
        goto done;
    }
    s = ascent_predict(predictor, histories, batch * t * 3, batch, points, batch * k * fl * 3,
                       probabilities, batch * k);
    if (s != ASCENT_STATUS_OK) {
        rc = fail("predict", s);
        goto done;
    }

    printf("{\"frame\": %ld, \"aircraft\": [", last);
    for (size_t b = 0; b < batch; b++) {
        const float *now = histories + (b * t + t - 1) * 3;
        printf("%s\n  {\"id\": \"%s\", \"position\": [%.9g, %.9g, %.9g], \"modes\": [", b ? "," : "",
               rows.rows[first[b]].id, now[0], now[1], now[2]);
        /* Modes by probability, most probable first; ties keep the model's order. */
        size_t order[256];
        for (size_t m = 0; m < k && m < 256; m++) {
            size_t j = m;
            while (j > 0 && probabilities[b * k + order[j - 1]] < probabilities[b * k + m]) {
                order[j] = order[j - 1];
                j--;
            }
            order[j] = m;
        }
        for (size_t i = 0; i < k && i < 256; i++) {
            size_t m = order[i];
            printf("%s\n    {\"mode\": %zu, \"probability\": %.9g, \"points\": [", i ? "," : "", m,
                   probabilities[b * k + m]);
            for (size_t j = 0; j < fl; j++) {
                const float *p = points + ((b * k + m) * fl + j) * 3;
                printf("%s[%.17g, %.9g, %.9g, %.9g]", j ? ", " : "", (double)(j + 1) * c.fut_dt_s,
                       p[0], p[1], p[2]);
            }
            printf("]}");
        }
        printf("]}");
    }
    printf("\n]}\n");
    rc = 0;

done:
    free(points);
    free(probabilities);
    free(histories);
    free(first);
    free(rows.rows);
    ascent_predictor_free(predictor);
    ascent_model_free(model);
    return rc;
}
