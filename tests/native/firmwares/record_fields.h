/* The record's fields (record.c): offsets of the Appendix C layout, docs/telemetry.md. */
#define RECORD_BYTES 98
void right_aligned(char out[5], unsigned int value);
void take_gga(char *record, const char *sentence);
void take_vtg(char *record, const char *sentence);
void take_codes(char *record, const unsigned int codes[4]);
