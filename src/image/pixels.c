/* Pixel values: how the filtered float pixels become a file's samples, as
 * RISpec 3.2 defines it (sections 4.1.2 and 4.1.3, the imaging pipeline):
 *
 *   exposure:  colour = (colour * gain) ^ (1 / gamma)
 *   transfer:  coil's Option "coil" "string transfer": "linear" (RISpec's
 *              pipeline, the default) or "srgb" (IEC 61966-2-1)
 *   quantize:  value = round(one * value + dither * random()), clamped to
 *              [min, max], random() uniform in [-1, 1]; a Display's own
 *              "quantize" [zero one min max] maps 0 to zero (PRMan, Aqsis):
 *              round(zero + value * (one - zero) + dither * random())
 *
 * Alpha is quantized but never exposed or encoded; colour is exposed as the
 * premultiplied value RISpec's pipeline carries. The dither's draw is a hash
 * of (seed, pixel, channel), so it is the same for any bucket order or
 * thread count. */
#include <math.h>

#include "image/image.h"
#include "image/pixels.h"

#define DITHER_STREAM 0x44495448ull /* "DITH": the dither's own random stream */

void coil_pixel_values_default(coil_pixel_values *v)
{
    v->given = 1;
    v->zero = 0.0f;
    v->gain = 1.0f;
    v->gamma = 1.0f;
    v->transfer = COIL_TRANSFER_LINEAR;
    v->one = 255.0f;
    v->qmin = 0.0f;
    v->qmax = 255.0f;
    v->dither = 0.5f;
    v->seed = 0;
}

coil_pixel_values coil_pixel_values_for(const coil_display *d)
{
    coil_pixel_values v = d->values;
    if (!v.given) {
        coil_pixel_values_default(&v);
        v.dither = 0.0f;
        v.transfer = COIL_TRANSFER_LINEAR;
        if (d->bits == 16) v.one = v.qmax = 65535.0f;
    }
    return v;
}

int coil_pixel_bits(const coil_pixel_values *v)
{
    if (v->one == 0.0f) return 32;
    return v->qmax <= 255.0f ? 8 : 16;
}

float coil_pixel_expose(const coil_pixel_values *v, float c)
{
    float x = c * v->gain;
    if (v->gamma == 1.0f || !(x > 0.0f)) return x;
    return (float)pow((double)x, 1.0 / (double)v->gamma);
}

float coil_pixel_transfer(const coil_pixel_values *v, float x)
{
    if (v->transfer == COIL_TRANSFER_SRGB) return coil_linear_to_srgb(x > 0.0f ? x : 0.0f);
    return x;
}

/* coil_random4's draw for (px, py) up to the channel: its hash4 is the
 * same for the four channels of a pixel. */
uint64_t coil_pixel_dither_key(const coil_pixel_values *v, int px, int py)
{
    if (v->dither == 0.0f) return 0;
    return coil_hash4(v->seed, DITHER_STREAM, (uint64_t)(uint32_t)px, (uint64_t)(uint32_t)py);
}

unsigned coil_pixel_quantize_keyed(const coil_pixel_values *v, float x, uint64_t key, int channel)
{
    return coil_pixel_quantize_inline(v, x, key, channel);
}

unsigned coil_pixel_quantize(const coil_pixel_values *v, float x, int px, int py, int channel)
{
    return coil_pixel_quantize_keyed(v, x, coil_pixel_dither_key(v, px, py), channel);
}
