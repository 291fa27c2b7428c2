/* No main(): the build is refused with a line naming it. */
#include <msp430x14x.h>
void helper(void) { P1OUT = 1; }
