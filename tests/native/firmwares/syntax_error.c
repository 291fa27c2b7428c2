/* Does not compile: a missing semicolon on line 5. */
#include <msp430x14x.h>
void main(void)
{
    P1OUT = 1
    for (;;) { }
}
