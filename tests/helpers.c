#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "helpers.h"

vm_pipeline *th_load(const char *yaml, vm_registry *reg, vm_diag *d, char *file, int flen)
{
	char tmpl[] = "/tmp/vmflow-test-XXXXXX.yaml";
	int fd = mkstemps(tmpl, 5);
	ck_assert_int_ge(fd, 0);
	ck_assert_int_eq(write(fd, yaml, strlen(yaml)), (ssize_t)strlen(yaml));
	close(fd);
	if (file)
		snprintf(file, flen, "%s", tmpl);
	vm_pipeline *pl = vm_pipeline_load(tmpl, NULL, 0, reg, d);
	if (!file)
		unlink(tmpl);
	return pl;
}

void th_run_into(th_run *t, const char *yaml, const char *out, long max_steps, int resume)
{
	memset(t, 0, sizeof *t);
	t->reg = vm_registry_new();
	t->pl = th_load(yaml, t->reg, &t->d, t->file, sizeof t->file);
	if (!t->pl)
		ck_abort_msg("pipeline failed to load:\n%s", th_diag_text(&t->d));
	vm_run_opts o = {.outdir = out, .limit_steps = max_steps > 0, .max_steps = max_steps,
			 .resume = resume};
	if (vm_run_create(&t->run, t->pl, &o, &t->d))
		ck_abort_msg("run failed to start:\n%s", th_diag_text(&t->d));
	t->m = vm_run_mesh(t->run);
	t->ctx = vm_run_ctx(t->run);
}

void th_open(th_run *t, const char *yaml, const char *outdir)
{
	th_run_into(t, yaml, outdir, 0, 0);
}

void th_close(th_run *t)
{
	vm_run_free(t->run);
	vm_pipeline_free(t->pl);
	vm_registry_free(t->reg);
	vm_diag_free(&t->d);
	unlink(t->file);
}

double th_eval(th_run *t)
{
	if (vm_run_eval(t->run, &t->d))
		ck_abort_msg("eval failed: %s", th_diag_text(&t->d));
	return t->ctx->energy;
}

const char *th_diag_text(const vm_diag *d)
{
	static char buf[16384];
	buf[0] = 0;
	for (int i = 0; i < d->n; i++)
		snprintf(buf + strlen(buf), sizeof buf - strlen(buf), "%s\n", d->msg[i]);
	return buf;
}

void th_tmpdir(char *buf, int len)
{
	snprintf(buf, len, "/tmp/vmflow-test-XXXXXX");
	ck_assert_ptr_nonnull(mkdtemp(buf));
}

double th_max_abs(const double *a, int n)
{
	double m = 0;
	for (int i = 0; i < n; i++)
		if (fabs(a[i]) > m)
			m = fabs(a[i]);
	return m;
}

int th_main(Suite *s)
{
	SRunner *sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	int nf = srunner_ntests_failed(sr);
	srunner_free(sr);
	return nf ? 1 : 0;
}

int th_count_lines(const char *path)
{
	FILE *f = fopen(path, "r");
	ck_assert_msg(f != NULL, "cannot open %s", path);
	int lines = 0;
	char buf[512];
	while (fgets(buf, sizeof buf, f))
		if (strchr(buf, '\n') || feof(f))
			lines++;
	fclose(f);
	return lines;
}
