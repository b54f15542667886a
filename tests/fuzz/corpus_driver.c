/*
** Runs a fuzzing harness's entry point over every file of the corpus folders
** named on the command line, without libFuzzer, so that the ordinary builds
** (gcc, and the ASan+UBSan one) read the seeds and every crash once found.
** Each file is one case: "PASS name" when the entry point returns; a crash
** ends the binary, which the test log shows as a failure after "RUN name".
** A folder that is missing or empty is a failure: a corpus that is not read
** tests nothing.
*/
#include "fuzz.h"

#include <dirent.h>
#include <string.h>

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int read_whole(const char *path, uint8_t **data, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    size_t capacity = 4096, n = 0;
    uint8_t *buf = malloc(capacity);
    for (size_t got; buf && (got = fread(buf + n, 1, capacity - n, f)) > 0;) {
        n += got;
        if (n == capacity) {
            uint8_t *grown = realloc(buf, capacity *= 2);
            if (!grown) free(buf);
            buf = grown;
        }
    }
    int failed = ferror(f) || !buf;
    fclose(f);
    if (failed) {
        free(buf);
        return -1;
    }
    *data = buf;
    *size = n;
    return 0;
}

/* The files of one folder, in name order; returns the count read, -1 when the
** folder cannot be listed. */
static int run_folder(const char *folder)
{
    DIR *dir = opendir(folder);
    if (!dir) return -1;
    char *names[4096];
    int count = 0;
    for (struct dirent *e; (e = readdir(dir)) && count < 4096;)
        if (e->d_name[0] != '.') names[count++] = strdup(e->d_name);
    closedir(dir);
    qsort(names, (size_t)count, sizeof names[0], by_name);
    int read = 0;
    for (int k = 0; k < count; k++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", folder, names[k]);
        uint8_t *data;
        size_t size;
        printf("RUN  %s\n", path);
        fflush(stdout);
        if (read_whole(path, &data, &size) == 0) {
            LLVMFuzzerTestOneInput(data, size);
            free(data);
            printf("PASS %s\n", path);
            read++;
        } else {
            printf("FAIL %s: cannot read it\n", path);
        }
        free(names[k]);
    }
    return read == count ? read : -1;
}

int main(int argc, char **argv)
{
    int passed = 0, failed = 0;
    for (int a = 1; a < argc; a++) {
        int n = run_folder(argv[a]);
        if (n > 0) passed += n;
        else {
            printf("FAIL %s: expected a folder of corpus files\n", argv[a]);
            failed++;
        }
    }
    if (argc < 2) printf("FAIL expected corpus folders as arguments\n"), failed++;
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
