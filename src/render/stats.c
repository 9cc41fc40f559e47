/* What a render's --stats stages add up to (include/coil/coil.h). */
#include "coil/coil.h"

double coil_render_stats_staged(const coil_render_stats *s)
{
    /* Each worker's stages follow one another in its own thread, so their
     * sum over threads, over the thread count, is the workers' wall clock
     * (idle included). Patch bounding is part of setup; output written
     * while the workers ran is inside their time, only its tail is not. */
    double workers = s->seconds_dice + s->seconds_shade + s->seconds_sample + s->seconds_filter + s->seconds_bucket +
                     s->seconds_wait + s->seconds_idle;
    return s->seconds_setup + s->seconds_shadow + workers / (s->threads > 0 ? s->threads : 1) + s->seconds_output_tail;
}
