/* The command-line tool as a user meets it: exit codes, messages, files. */
#include "test_common.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

typedef struct run_result {
    int code;
    char err[8192];
} run_result;

/* Runs `coil ARGS` with stderr captured; stdout discarded. */
static run_result run(const char *args)
{
    const char *bin = getenv("COIL_BIN");
    assert_non_null(bin);
    char errpath[] = "/tmp/coil-cli-err-XXXXXX";
    int fd = mkstemp(errpath);
    assert_true(fd >= 0);
    close(fd);
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s %s >/dev/null 2>%s", bin, args, errpath);
    int status = system(cmd);
    run_result r;
    memset(&r, 0, sizeof r);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    FILE *f = fopen(errpath, "r");
    if (f) {
        size_t n = fread(r.err, 1, sizeof r.err - 1, f);
        r.err[n] = 0;
        fclose(f);
    }
    unlink(errpath);
    return r;
}

static char tmpdir[256];

static int make_dir(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/coil-cli-XXXXXX");
    assert_non_null(mkdtemp(tmpdir));
    return 0;
}

static int remove_dir(void **state)
{
    (void)state;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static void write_file(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static int count_files(void)
{
    DIR *d = opendir(tmpdir);
    assert_non_null(d);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (e->d_name[0] != '.') n++;
    closedir(d);
    return n;
}

static void help_and_version(void **state)
{
    (void)state;
    assert_int_equal(run("--help").code, 0);
    assert_int_equal(run("--version").code, 0);
    run_result r = run("");
    assert_int_equal(r.code, 2);
    assert_non_null(strstr(r.err, "usage"));
    r = run("render --bogus");
    assert_int_equal(r.code, 2);
    assert_non_null(strstr(r.err, "unknown option '--bogus'"));
    r = run("render --samples 0x4");
    assert_int_equal(r.code, 2);
}

static void renders_a_scene_to_png_and_exr(void **state)
{
    (void)state;
    write_file("ok.rib", "Format 32 24 1\nProjection \"perspective\" \"fov\" 40\nWorldBegin\n"
                         "LightSource \"distantlight\" 1\nSurface \"matte\"\nTranslate 0 0 4\n"
                         "Sphere 1 -1 1 360\nWorldEnd\n");
    char args[1024];
    snprintf(args, sizeof args, "render %s/ok.rib -o %s/ok.png --quiet --threads 2 --samples 2x2 "
             "--filter catmull-rom", tmpdir, tmpdir);
    assert_int_equal(run(args).code, 0);
    snprintf(args, sizeof args, "render %s/ok.rib -o %s/ok.exr --quiet --stats --filter sinc:3", tmpdir, tmpdir);
    run_result r = run(args);
    assert_int_equal(r.code, 0);
    assert_non_null(strstr(r.err, "micropolygons"));
    char path[512];
    struct stat st;
    snprintf(path, sizeof path, "%s/ok.png", tmpdir);
    assert_int_equal(stat(path, &st), 0);
    snprintf(path, sizeof path, "%s/ok.exr", tmpdir);
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(count_files(), 3); /* no temporary files left */
}

static void malformed_scene_exits_2_and_writes_nothing(void **state)
{
    (void)state;
    write_file("bad.rib", "Format 32 24 1\nDisplay \"bad.png\" \"file\" \"rgba\"\nWorldBegin\n"
                          "Sphere 1 -1 1 [360\nWorldEnd\n");
    char args[1024];
    snprintf(args, sizeof args, "render %s/bad.rib -o %s/bad.png", tmpdir, tmpdir);
    run_result r = run(args);
    assert_int_equal(r.code, 2);
    char want[512];
    snprintf(want, sizeof want, "%s/bad.rib:", tmpdir);
    assert_non_null(strstr(r.err, want));
    assert_non_null(strstr(r.err, "error:"));
    assert_int_equal(count_files(), 1);
}

static void missing_scene_exits_2(void **state)
{
    (void)state;
    char args[1024];
    snprintf(args, sizeof args, "render %s/nope.rib -o %s/nope.png", tmpdir, tmpdir);
    run_result r = run(args);
    assert_int_equal(r.code, 2);
    assert_non_null(strstr(r.err, "nope.rib"));
    assert_int_equal(count_files(), 0);
}

static void unwritable_output_exits_1(void **state)
{
    (void)state;
    write_file("ok.rib", "Format 8 8 1\nWorldBegin\nSphere 1 -1 1 360\nWorldEnd\n");
    char args[1024];
    snprintf(args, sizeof args, "render %s/ok.rib -o %s/no/such/dir/x.png --quiet", tmpdir, tmpdir);
    run_result r = run(args);
    assert_int_equal(r.code, 1);
    assert_non_null(strstr(r.err, "x.png"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(help_and_version),
        cmocka_unit_test_setup_teardown(renders_a_scene_to_png_and_exr, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(malformed_scene_exits_2_and_writes_nothing, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(missing_scene_exits_2, make_dir, remove_dir),
        cmocka_unit_test_setup_teardown(unwritable_output_exits_1, make_dir, remove_dir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
