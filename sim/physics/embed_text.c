/* embed_text.c -- a build-time tool: write a text file as a C array, so the
 * program carries the table it was built with (the accuracy table of
 * accuracy.h, whose source is tests/bench/results/accuracy.csv).
 *     embed_text IN OUT SYMBOL NAME
 * writes OUT defining  const char SYMBOL[] (the bytes of IN, NUL-ended),
 * const unsigned long SYMBOL_len  and  const char SYMBOL_name[] = NAME.
 * Exit 1 with a message on stderr when IN cannot be read or OUT written. */
#include <stdio.h>
#include <string.h>

int
main(int argc, char **argv)
{
	FILE *in, *out;
	unsigned long n = 0;
	int ch;

	if (argc != 5) {
		fprintf(stderr, "usage: embed_text IN OUT SYMBOL NAME\n");
		return 1;
	}
	if ((in = fopen(argv[1], "rb")) == NULL) {
		perror(argv[1]);
		return 1;
	}
	if ((out = fopen(argv[2], "w")) == NULL) {
		perror(argv[2]);
		fclose(in);
		return 1;
	}
	fprintf(out, "/* made by embed_text from %s: do not edit */\n", argv[4]);
	fprintf(out, "extern const char %s[];\nextern const unsigned long %s_len;\n"
		"extern const char %s_name[];\n", argv[3], argv[3], argv[3]);
	fprintf(out, "const char %s[] = {\n", argv[3]);
	while ((ch = getc(in)) != EOF) {
		fprintf(out, "%d,%s", ch, ++n % 20 == 0 ? "\n" : "");
	}
	fprintf(out, "0 };\nconst unsigned long %s_len = %luUL;\n", argv[3], n);
	fprintf(out, "const char %s_name[] = \"", argv[3]);
	for (const char *p = argv[4]; *p; p++)
		fprintf(out, *p == '"' || *p == '\\' ? "\\%c" : "%c", *p);
	fprintf(out, "\";\n");
	fclose(in);
	if (fclose(out) != 0) {
		perror(argv[2]);
		return 1;
	}
	return 0;
}
