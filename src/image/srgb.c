/* The sRGB transfer function, IEC 61966-2-1:1999 section 5.2 (encoding) and
 * 5.3 (decoding): a linear segment near black joined to a 2.4 power curve.
 * Evaluated in double so that 8- and 16-bit quantisation sees the exact curve. */
#include <math.h>

#include "image/image.h"

/* Linear light to the encoded value. Inputs at or below the 0.0031308 knee
 * (including negatives) use the linear segment. */
float coil_linear_to_srgb(float v)
{
    double x = v;
    if (x <= 0.0031308) return (float)(12.92 * x);
    return (float)(1.055 * pow(x, 1.0 / 2.4) - 0.055);
}

/* The encoded value back to linear light; the knee is 0.04045 = 12.92 * 0.0031308
 * (rounded as the standard gives it). */
float coil_srgb_to_linear(float v)
{
    double x = v;
    if (x <= 0.04045) return (float)(x / 12.92);
    return (float)pow((x + 0.055) / 1.055, 2.4);
}
