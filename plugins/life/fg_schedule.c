/* When the lids close, where the eyes look, how the head moves (fg_life.h).
 * Every draw comes from the caller's generator, in a fixed order, so a seed
 * gives the same curves on every machine. */
#include "fg_life.h"

#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846

size_t fg_life_pauses(const fg_phonemes *ph, double min_pause, fg_pause *out, size_t max) {
    size_t n = 0;
    int words_before = 0;
    for (size_t i = 0; i < ph->count; i++) {
        const fg_phoneme *p = &ph->items[i];
        if (p->cls != FG_PH_PAUSE) {
            words_before = 1;
            continue;
        }
        if (p->end - p->start < min_pause) continue;
        if (n < max) out[n] = (fg_pause){p->start, p->end, words_before};
        n++;
    }
    return n < max ? n : max;
}

/* Log-normal with the given median and spread (sigma of the log). */
static double lognormal(fg_rng *r, double median, double sigma) {
    double u1 = fg_rng_uniform(r), u2 = fg_rng_uniform(r);
    double z = sqrt(-2 * log(1 - u1)) * cos(2 * PI * u2);
    return median * exp(sigma * z);
}

static int in_pause(const fg_pause *ps, size_t n, double t) {
    for (size_t i = 0; i < n; i++)
        if (t >= ps[i].start && t < ps[i].end) return 1;
    return 0;
}

/* One blink: closing over a third of its duration, opening over the rest
 * (lids open more slowly than they close), peak 1 on frame `mid`. */
static void add_blink(float *out, size_t F, double fps, size_t mid, double duration) {
    double close = duration / 3, open = duration - close, tm = (double)mid / fps;
    for (size_t f = 0; f < F; f++) {
        double t = (double)f / fps - tm, a;
        if (t < -close || t > open) continue;
        a = t <= 0 ? cos(0.5 * PI * t / close) : cos(0.5 * PI * t / open);
        a *= a;
        if (f == mid) a = 1;
        if (a > out[f]) out[f] = (float)a;
    }
}

#define MAX_PAUSES 256
#define MAX_BLINKS 4096

size_t fg_life_blink_curve(const fg_phonemes *ph, double fps, size_t F, const fg_blink_opts *o, fg_rng *rng, float *out,
                           size_t *mids, size_t max_mid) {
    memset(out, 0, F * sizeof *out);
    fg_pause ps[MAX_PAUSES];
    size_t np = fg_life_pauses(ph, 0.15, ps, MAX_PAUSES), nb = 0;
    double T = (double)F / fps, gap = 60.0 / o->rate_per_min;
    double times[MAX_BLINKS], durs[MAX_BLINKS];
    /* Pauses and phrase ends: a short blink early in the pause, often. */
    for (size_t i = 0; i < np && nb < MAX_BLINKS; i++) {
        double chance = ps[i].phrase_end ? o->pause_chance : 0.5 * o->pause_chance;
        double u = fg_rng_uniform(rng), at = fg_rng_uniform(rng);
        if (u >= chance) continue;
        double len = ps[i].end - ps[i].start;
        times[nb] = ps[i].start + (0.1 + 0.3 * at) * (len < 1.0 ? len : 1.0);
        durs[nb++] = 0.8 * o->duration;
    }
    /* Between them, random intervals (log-normal around the mean rate);
     * the next interval is shorter inside a pause. */
    double t = lognormal(rng, 0.6 * gap, 0.5);
    const double to_median = exp(-0.125); /* a log-normal of sigma 0.5 has mean = median x e^(1/8) */
    while (t < T && nb < MAX_BLINKS) {
        int near = 0;
        for (size_t i = 0; i < nb; i++)
            if (fabs(times[i] - t) < 1.2 * o->duration + 0.3) near = 1;
        int pause = in_pause(ps, np, t);
        if (!near) {
            times[nb] = t;
            durs[nb++] = pause ? 0.8 * o->duration : o->duration;
        }
        t += lognormal(rng, (pause ? 0.5 : 1.0) * gap * to_median, 0.5);
    }
    size_t kept = 0;
    for (size_t i = 0; i < nb; i++) {
        double m = floor(times[i] * fps + 0.5);
        if (m < 1 || m >= (double)F - 1) continue;
        add_blink(out, F, fps, (size_t)m, durs[i]);
        if (kept < max_mid) mids[kept] = (size_t)m;
        kept++;
    }
    return kept;
}

/* Minimum-jerk profile from 0 to 1. */
static double min_jerk(double s) { return s <= 0 ? 0 : s >= 1 ? 1 : s * s * s * (10 - 15 * s + 6 * s * s); }

size_t fg_life_gaze_curve(const fg_phonemes *ph, double fps, size_t F, const fg_gaze_opts *o, fg_rng *rng, float *yaw,
                          float *pitch) {
    double T = (double)F / fps, range = o->range_deg * PI / 180;
    double y0 = 0, p0 = 0, t = 0;
    size_t saccades = 0, f = 0;
    fg_pause ps[MAX_PAUSES];
    size_t np = fg_life_pauses(ph, 0.15, ps, MAX_PAUSES);
    while (f < F) {
        double fix = lognormal(rng, o->fixation, 0.45);
        double y1, p1, chance = o->aversion;
        /* Speakers look away as a phrase starts and back to the listener
         * when it ends. */
        double next = t + fix;
        for (size_t i = 0; i < np; i++) {
            if (next >= ps[i].start && next < ps[i].end && ps[i].phrase_end) chance = 0;
            else if (next >= ps[i].end && next < ps[i].end + 0.5) chance = 2 * chance < 1 ? 2 * chance : 1;
        }
        if (fg_rng_uniform(rng) < chance) {
            /* Away from the listener: mostly sideways, a little up or down. */
            double ang = 2 * PI * fg_rng_uniform(rng), r = range * (0.4 + 0.6 * fg_rng_uniform(rng));
            y1 = r * cos(ang), p1 = 0.6 * r * sin(ang);
        } else {
            /* Back on the listener's face: a small offset between their eyes and mouth. */
            y1 = range * 0.08 * (2 * fg_rng_uniform(rng) - 1);
            p1 = range * 0.06 * (2 * fg_rng_uniform(rng) - 1);
        }
        /* Hold the fixation, then a saccade of the main-sequence duration. */
        double end_fix = t + fix;
        for (; f < F && (double)f / fps < end_fix; f++) yaw[f] = (float)y0, pitch[f] = (float)p0;
        if (f >= F || end_fix >= T) break;
        double amp = sqrt((y1 - y0) * (y1 - y0) + (p1 - p0) * (p1 - p0)) * 180 / PI;
        double dur = 0.021 + 0.0022 * amp;
        for (; f < F && (double)f / fps < end_fix + dur; f++) {
            double s = min_jerk(((double)f / fps - end_fix) / dur);
            yaw[f] = (float)(y0 + (y1 - y0) * s), pitch[f] = (float)(p0 + (p1 - p0) * s);
        }
        y0 = y1, p0 = p1, t = end_fix + dur;
        saccades++;
    }
    return saccades;
}

/* A nod's response: rises to 1 at tau and decays (critically damped). */
static double nod_kernel(double t, double tau) { return t <= 0 ? 0 : (t / tau) * exp(1 - t / tau); }

void fg_life_head_curve(const fg_phonemes *ph, double fps, size_t F, const fg_head_opts *o, fg_rng *rng, float *pitch,
                        float *yaw, float *roll) {
    double deg = PI / 180;
    memset(pitch, 0, F * sizeof *pitch);
    /* Stress: a vowel longer than 1.3 × the median vowel, or the first vowel
     * of a phrase, gets a nod (down and back) at its onset. */
    double durs[512];
    size_t nv = 0;
    for (size_t i = 0; i < ph->count && nv < 512; i++)
        if (ph->items[i].cls == FG_PH_VOWEL || ph->items[i].cls == FG_PH_DIPHTHONG)
            durs[nv++] = ph->items[i].end - ph->items[i].start;
    double median = 0;
    for (size_t i = 0; i < nv; i++) { /* the median by counting: nv is small */
        size_t below = 0;
        for (size_t k = 0; k < nv; k++) below += durs[k] < durs[i];
        if (below == nv / 2) median = durs[i];
    }
    int phrase_start = 1;
    for (size_t i = 0; i < ph->count; i++) {
        const fg_phoneme *p = &ph->items[i];
        if (p->cls == FG_PH_PAUSE) {
            if (p->end - p->start >= 0.15) phrase_start = 1;
            continue;
        }
        if (p->cls != FG_PH_VOWEL && p->cls != FG_PH_DIPHTHONG) continue;
        double d = p->end - p->start, a = fg_rng_uniform(rng);
        if (!(phrase_start || d > 1.3 * median)) continue;
        phrase_start = 0;
        double amp = o->nod_deg * deg * (0.6 + 0.4 * a);
        for (size_t f = 0; f < F; f++) pitch[f] -= (float)(amp * nod_kernel((double)f / fps - p->start, 0.18));
    }
    /* Turns: a target drawn at each phrase start, approached smoothly
     * (first-order, 0.6 s); the head also settles slightly down in pauses. */
    fg_pause ps[MAX_PAUSES];
    size_t np = fg_life_pauses(ph, 0.15, ps, MAX_PAUSES);
    double target = o->turn_deg * deg * (2 * fg_rng_uniform(rng) - 1), tilt = 0.3 * target, y = 0, r = 0, settle = 0;
    double k = 1 - exp(-1.0 / (0.6 * fps));
    size_t next = 0;
    for (size_t f = 0; f < F; f++) {
        double t = (double)f / fps;
        while (next < np && t >= ps[next].end) {
            target = o->turn_deg * deg * (2 * fg_rng_uniform(rng) - 1);
            tilt = 0.3 * o->turn_deg * deg * (2 * fg_rng_uniform(rng) - 1);
            next++;
        }
        int paused = next < np && t >= ps[next].start;
        y += k * (target - y);
        r += k * (tilt - r);
        settle += k * ((paused ? -0.4 * o->nod_deg * deg : 0) - settle);
        yaw[f] = (float)y;
        roll[f] = (float)r;
        pitch[f] += (float)settle;
    }
}
