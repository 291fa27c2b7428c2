/* intrinsics.h (IAR EW430): the same intrinsics as in430.h. */
#include <in430.h>
