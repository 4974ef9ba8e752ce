/* test_text.c - reading a whole file under a size limit (lib/text.c, the
 * reader behind uvt_scene_load and uvt_mesh_load_obj): files of
 * max_bytes - 1, max_bytes and max_bytes + 1 bytes, for limits on both
 * sides of the buffer's growth steps (16384 bytes, doubling), including
 * every 2^k - 1 where the old capacity check refused a file of exactly
 * max_bytes. The bytes read back are compared with the bytes written.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "../lib/text.h"

static char dir[4096];

static unsigned char byte_at(size_t i) { return (unsigned char)('a' + (i * 7 + 3) % 26); }

/* Writes n bytes to dir/f and returns its path (static buffer). */
static const char *write_n(size_t n)
{
    static char path[4200];
    FILE *f;
    size_t i;
    snprintf(path, sizeof path, "%s/f", dir);
    f = fopen(path, "wb");
    if (!f) return NULL;
    for (i = 0; i < n; i++) putc(byte_at(i), f);
    if (fclose(f) != 0) return NULL;
    return path;
}

static void check_one(size_t max_bytes, size_t n)
{
    const char *path = write_n(n);
    char *data = (char *)1;
    size_t len = 12345, i;
    uvt_diag d;
    uvt_status st;
    memset(&d, 0, sizeof d);
    CHECK(path != NULL);
    if (!path) return;
    st = uvt__read_file(path, max_bytes, &data, &len, &d);
    if (n <= max_bytes) {
        if (st != UVT_OK) fprintf(stderr, "    max_bytes %lu, file of %lu bytes: %s\n",
                                  (unsigned long)max_bytes, (unsigned long)n, d.message);
        CHECK_INT(st, UVT_OK);
        CHECK_INT(len, n);
        if (st == UVT_OK && data) {
            for (i = 0; i < n; i++)
                if ((unsigned char)data[i] != byte_at(i)) break;
            CHECK_INT(i, n);
            CHECK_INT(data[n], 0);
        }
    } else {
        char want[96];
        CHECK_INT(st, UVT_ERR_LIMIT);
        CHECK(data == NULL && len == 0);
        snprintf(want, sizeof want, "file is larger than %lu bytes", (unsigned long)max_bytes);
        CHECK_STR(d.message, want);
    }
    if (st == UVT_OK) free(data);
}

int main(void)
{
    static const size_t fixed[] = {0, 1, 2, 100, 16382, 16383, 16384, 16385, 32766, 32767,
                                   32768, 49151, 65535, 65536, 131071, 262143, 262144};
    const char *tmp = getenv("TMPDIR");
    size_t k;
    printf("test_text\n");
    snprintf(dir, sizeof dir, "%s/uvt_text_XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    for (k = 0; k < sizeof fixed / sizeof fixed[0]; k++) {
        size_t m = fixed[k];
        if (m > 0) check_one(m, m - 1);
        check_one(m, m);
        check_one(m, m + 1);
    }
    {
        char path[4200];
        snprintf(path, sizeof path, "%s/f", dir);
        remove(path);
        rmdir(dir);
    }
    return check_done();
}
