/* Filling record fields from NMEA text (record.c's second file). */
#include <string.h>
#include "record_fields.h"

/* The start of field n (0 = the sentence type) of a sentence without its '$'. */
static const char *field(const char *sentence, unsigned int n)
{
    const char *p = sentence;
    while (n > 0 && *p) {
        if (*p++ == ',')
            n--;
    }
    return p;
}

/* Copy a field's text, at most width characters, NUL-padded. */
static void copy(char *to, const char *from, unsigned int width)
{
    unsigned int k = 0;
    while (k < width && from[k] && from[k] != ',' && from[k] != '*') {
        to[k] = from[k];
        k++;
    }
    while (k < width)
        to[k++] = 0;
}

void right_aligned(char out[5], unsigned int value)
{
    int k;
    for (k = 4; k >= 0; k--) {
        out[k] = (char)(value || k == 4 ? '0' + value % 10 : ' ');
        value /= 10;
    }
}

void take_gga(char *record, const char *sentence)
{
    const char *lat = field(sentence, 2), *lon = field(sentence, 4);
    copy(record + 69, field(sentence, 1), 6);       /* hhmmss */
    copy(record + 2, lat, 2);                       /* ddmm.mmmm: degrees, minutes */
    copy(record + 5, lat + 2, 7);
    copy(record + 13, lon, 3);                      /* dddmm.mmmm */
    copy(record + 17, lon + 3, 7);
    copy(record + 25, field(sentence, 9), 7);       /* height, m MSL */
    memcpy(record + 33, "12.345", 6);               /* the airspeed field's constant */
}

void take_vtg(char *record, const char *sentence)
{
    const char *course = field(sentence, 1);
    unsigned int k = 0;
    while (k < 3 && course[k] >= '0' && course[k] <= '9')
        k++;
    copy(record + 40, course, k);                   /* whole degrees */
    memset(record + 40 + k, 0, 3 - k);
    copy(record + 44, field(sentence, 7), 6);       /* km/h */
    memcpy(record + 76, "0.000", 6);                /* pitch and roll commands, deg */
    memcpy(record + 83, "0.000", 6);
}

void take_codes(char *record, const unsigned int codes[4])
{
    right_aligned(record + 51, codes[1]);
    right_aligned(record + 57, codes[2]);
    right_aligned(record + 63, codes[3]);
    right_aligned(record + 90, codes[0]);
}
