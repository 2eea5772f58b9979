/*
 * What examples/c/cosim.c and cosim3.c read from a modelDescription.xml: an attribute of
 * the root element (the GUID, the instantiationToken) and a variable's value reference.
 * A string search, enough for the descriptions fmu-pack writes; a real importer parses XML.
 */
#ifndef WORMGEAR_EXAMPLE_MODEL_DESCRIPTION_H
#define WORMGEAR_EXAMPLE_MODEL_DESCRIPTION_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) { free(s); s = NULL; }
    if (s) s[n] = '\0';
    fclose(f);
    return s;
}

/* The value of attribute `attr` in the element starting at `from`. */
static int attribute(const char *from, const char *attr, char *out, size_t cap) {
    char key[64];
    snprintf(key, sizeof key, " %s=\"", attr);
    const char *p = strstr(from, key);
    if (!p) return 0;
    p += strlen(key);
    const char *q = strchr(p, '"');
    if (!q || (size_t)(q - p) >= cap) return 0;
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = '\0';
    return 1;
}

/* The value reference of variable `name` (exits if there is none). */
static unsigned int value_reference(const char *xml, const char *name) {
    char key[128], vr[32];
    snprintf(key, sizeof key, "name=\"%s\"", name);
    const char *p = strstr(xml, key);
    if (!p || !attribute(p, "valueReference", vr, sizeof vr)) {
        fprintf(stderr, "variable %s not found\n", name);
        exit(2);
    }
    return (unsigned int)strtoul(vr, NULL, 10);
}

#endif
