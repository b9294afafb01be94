/* fg_espeak — text → phonemes + audio with libespeak-ng.
 *
 * Why a child process per call: libespeak-ng 1.51 carries synthesis state
 * from one call to the next inside a process (the same text synthesized
 * twice gives audio a few samples apart), it cannot be re-initialised
 * after espeak_Terminate (it hangs), and some inputs make it speak
 * forever.  So every call forks; the child initialises espeak-ng from
 * scratch — exactly what the espeak-ng CLI does, whose output is the same
 * run to run — synthesizes, and sends the samples and phoneme events back
 * through a pipe.  The parent never initialises espeak-ng, waits with a
 * deadline and kills a child that overruns.  Calls are therefore
 * independent and may run in parallel.
 *
 * Timing: each phoneme event carries its start sample; the next event's
 * start is its end; the audio's end closes the last one.  Pauses arrive as
 * empty names; fg_utterance_finish merges and pads them. */
#define _POSIX_C_SOURCE 200809L
#include "fg_speech.h"

#include <espeak-ng/speak_lib.h>
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define MAGIC 0x66477350u  /* "PsGf" */
#define TRAILER 0x646e4521u
/* More audio than this (2 h at 22050 Hz) means espeak-ng is looping. */
#define MAX_SAMPLES ((size_t)22050 * 7200)
/* Silence put before a line that espeak-ng starts speaking at once. */
#define LEAD_IN_S 0.05

typedef struct ev { uint64_t sample; int32_t word; char name[36]; } ev;

typedef struct reply {
    uint32_t magic;
    int32_t rc;
    int32_t sample_rate;
    uint32_t pad_;
    uint64_t nsamples, nevents;
    char err[256];
} reply;

typedef struct collect {
    int16_t *pcm;
    size_t n, cap;
    ev *evs;
    size_t nev, evcap;
    int word;   /* current 0-based word index */
    int failed; /* 1 out of memory, 2 too long: stop synthesis */
} collect;

static collect *child_collect; /* the child's only state */

static int on_synth(short *wav, int numsamples, espeak_EVENT *events) {
    collect *c = child_collect;
    if (c->failed) return 1;
    if (numsamples > 0 && wav) {
        if (c->n + (size_t)numsamples > MAX_SAMPLES) { c->failed = 2; return 1; }
        if (c->n + (size_t)numsamples > c->cap) {
            size_t ncap = c->cap ? c->cap : 65536;
            while (ncap < c->n + (size_t)numsamples) ncap *= 2;
            int16_t *p = realloc(c->pcm, ncap * sizeof *p);
            if (!p) { c->failed = 1; return 1; }
            c->pcm = p;
            c->cap = ncap;
        }
        memcpy(c->pcm + c->n, wav, (size_t)numsamples * sizeof *wav);
        c->n += (size_t)numsamples;
    }
    for (espeak_EVENT *e = events; e && e->type != espeakEVENT_LIST_TERMINATED; e++) {
        if (e->type == espeakEVENT_WORD) {
            c->word = e->id.number - 1;
        } else if (e->type == espeakEVENT_PHONEME) {
            if (c->nev == c->evcap) {
                size_t ncap = c->evcap ? 2 * c->evcap : 256;
                ev *p = realloc(c->evs, ncap * sizeof *p);
                if (!p) { c->failed = 1; return 1; }
                c->evs = p;
                c->evcap = ncap;
            }
            ev *x = &c->evs[c->nev++];
            memset(x, 0, sizeof *x);
            x->sample = e->sample > 0 ? (uint64_t)e->sample : 0;
            x->word = c->word;
            /* Names are at most 8 bytes and not always terminated. */
            char raw[9];
            memcpy(raw, e->id.string, 8);
            raw[8] = 0;
            fg_ipa_clean(raw, x->name, sizeof x->name);
        }
    }
    return 0;
}

static int write_all(int fd, const void *buf, size_t n) {
    const char *p = buf;
    while (n) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

/* In the child: synthesize (text NULL: only check the voice) and reply. */
static void child_main(int fd, const char *text, const char *voice, int rate, int pitch) {
    collect c;
    memset(&c, 0, sizeof c);
    child_collect = &c;
    reply r;
    memset(&r, 0, sizeof r);
    r.magic = MAGIC;
    int sr = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL,
                               espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_PHONEME_IPA |
                                   espeakINITIALIZE_DONT_EXIT);
    if (sr <= 0) {
        r.rc = FG_EINTERNAL;
        snprintf(r.err, sizeof r.err, "espeak-ng: the library could not be initialised (is espeak-ng-data installed?)");
    } else if (espeak_SetVoiceByName(voice) != EE_OK) {
        r.rc = FG_EINVAL;
        snprintf(r.err, sizeof r.err, "espeak-ng: unknown voice \"%s\" (try \"en-us\", \"en\", \"de\", \"es\"; "
                 "`espeak-ng --voices` lists them)", voice);
    } else if (text) {
        espeak_SetSynthCallback(on_synth);
        espeak_SetParameter(espeakRATE, rate, 0);
        espeak_SetParameter(espeakPITCH, pitch, 0);
        if (espeak_Synth(text, strlen(text) + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8 | espeakENDPAUSE, NULL, NULL) != EE_OK ||
            espeak_Synchronize() != EE_OK) {
            if (!c.failed) {
                r.rc = FG_EINTERNAL;
                snprintf(r.err, sizeof r.err, "espeak-ng: synthesis failed");
            }
        }
        if (c.failed == 1) { r.rc = FG_ENOMEM; snprintf(r.err, sizeof r.err, "espeak-ng: out of memory"); }
        if (c.failed == 2) {
            r.rc = FG_EINVAL;
            snprintf(r.err, sizeof r.err, "espeak-ng: the text gives more than 2 hours of audio; split it");
        }
        r.sample_rate = sr;
    }
    if (r.rc == 0) {
        r.nsamples = c.n;
        r.nevents = c.nev;
    }
    uint32_t trailer = TRAILER;
    int bad = write_all(fd, &r, sizeof r) ||
              (r.nsamples && write_all(fd, c.pcm, c.n * sizeof *c.pcm)) ||
              (r.nevents && write_all(fd, c.evs, c.nev * sizeof *c.evs)) || write_all(fd, &trailer, sizeof trailer);
    _exit(bad ? 1 : 0);
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Read exactly n bytes before the deadline.  0 ok, -1 EOF/error, -2 timeout. */
static int read_all(int fd, void *buf, size_t n, double deadline) {
    char *p = buf;
    while (n) {
        double left = deadline - now_s();
        if (left <= 0) return -2;
        struct pollfd pfd = {fd, POLLIN, 0};
        int pr = poll(&pfd, 1, (int)(left * 1000) + 1);
        if (pr < 0 && errno == EINTR) continue;
        if (pr < 0) return -1;
        if (pr == 0) return -2;
        ssize_t got = read(fd, p, n);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) return -1;
        p += got;
        n -= (size_t)got;
    }
    return 0;
}

/* Run one request in a child.  On success *pcm / *evs are malloc'd. */
static int run_child(const char *text, const char *voice, int rate, int pitch, reply *r, int16_t **pcm, ev **evs,
                     char *err, size_t errlen) {
    *pcm = NULL;
    *evs = NULL;
    int fds[2];
    if (pipe(fds) != 0) {
        snprintf(err, errlen, "espeak-ng: cannot create a pipe: %s", strerror(errno));
        return FG_EINTERNAL;
    }
    fflush(NULL); /* the child must not inherit half-written stdio buffers */
    pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        snprintf(err, errlen, "espeak-ng: cannot start the synthesis process: %s", strerror(errno));
        return FG_EINTERNAL;
    }
    if (pid == 0) {
        close(fds[0]);
        child_main(fds[1], text, voice, rate, pitch);
    }
    close(fds[1]);
    /* espeak-ng runs far faster than real time: allow 10 s plus 5 ms per
     * byte of text (a full 16 KB line: ~90 s). */
    double deadline = now_s() + 10.0 + 0.005 * (double)(text ? strlen(text) : 0);
    int rc = FG_OK, st = read_all(fds[0], r, sizeof *r, deadline);
    uint32_t trailer = 0;
    if (st == 0 && r->magic != MAGIC) st = -1;
    if (st == 0 && r->rc == 0) {
        if (r->nsamples > MAX_SAMPLES || r->nevents > MAX_SAMPLES) st = -1;
        else {
            *pcm = malloc((size_t)(r->nsamples ? r->nsamples : 1) * sizeof **pcm);
            *evs = malloc((size_t)(r->nevents ? r->nevents : 1) * sizeof **evs);
            if (!*pcm || !*evs) {
                snprintf(err, errlen, "espeak-ng: out of memory");
                rc = FG_ENOMEM;
            } else {
                st = read_all(fds[0], *pcm, (size_t)r->nsamples * sizeof **pcm, deadline);
                if (st == 0) st = read_all(fds[0], *evs, (size_t)r->nevents * sizeof **evs, deadline);
            }
        }
    }
    if (rc == FG_OK && st == 0) st = read_all(fds[0], &trailer, sizeof trailer, deadline);
    if (st == -2) kill(pid, SIGKILL);
    close(fds[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (rc == FG_OK) {
        if (st == -2) {
            snprintf(err, errlen, "espeak-ng: synthesis did not finish in time (stopped); check the text");
            rc = FG_EINVAL;
        } else if (st != 0 || trailer != TRAILER) {
            snprintf(err, errlen, "espeak-ng: the synthesis process failed (%s %d)",
                     WIFSIGNALED(status) ? "signal" : "exit", WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
            rc = FG_EINTERNAL;
        } else if (r->rc != 0) {
            snprintf(err, errlen, "%s", r->err);
            rc = r->rc;
        }
    }
    if (rc != FG_OK) {
        free(*pcm);
        free(*evs);
        *pcm = NULL;
        *evs = NULL;
    }
    return rc;
}

int fg_espeak_check_voice(const char *voice, char *err, size_t errlen) {
    reply r;
    int16_t *pcm;
    ev *evs;
    if (!voice || !*voice) {
        snprintf(err, errlen, "espeak-ng: the voice is empty (e.g. \"en-us\")");
        return FG_EINVAL;
    }
    int rc = run_child(NULL, voice, 0, 0, &r, &pcm, &evs, err, errlen);
    free(pcm);
    free(evs);
    return rc;
}

static int only_space(const char *s) {
    for (; *s; s++)
        if (!isspace((unsigned char)*s)) return 0;
    return 1;
}

/* espeak-ng reports an empty-named (pause) phoneme at some word
 * boundaries between two vowels ("mainly in", "absolutely amazing") while
 * its audio goes on voicing from one to the other.  Drawn as a pause, the
 * mouth would shut for a few frames in mid-speech.  A pause between two
 * spoken phonemes whose audio is not silent is therefore split between its
 * neighbours.  espeak-ng's real pauses are digital silence. */
#define VOICED_PAUSE_RMS 0.01
static void drop_voiced_pauses(fg_utterance *u) {
    size_t w = 0;
    for (size_t i = 0; i < u->count; i++) {
        fg_phoneme *p = &u->phonemes[i];
        if (p->cls == FG_PH_PAUSE && w > 0 && i + 1 < u->count && u->phonemes[w - 1].cls != FG_PH_PAUSE &&
            u->phonemes[i + 1].cls != FG_PH_PAUSE) {
            size_t a = (size_t)lround(p->start * u->sample_rate), b = (size_t)lround(p->end * u->sample_rate);
            if (b > u->sample_count) b = u->sample_count;
            double e = 0;
            for (size_t k = a; k < b; k++) e += (double)u->samples[k] * u->samples[k];
            if (b > a && sqrt(e / (double)(b - a)) > VOICED_PAUSE_RMS) {
                double mid = 0.5 * (p->start + p->end);
                u->phonemes[w - 1].end = mid;
                u->phonemes[i + 1].start = mid;
                free((char *)p->symbol);
                continue;
            }
        }
        u->phonemes[w++] = *p;
    }
    u->count = w;
}

int fg_espeak_synth(const char *text, const char *voice, int rate_wpm, int pitch,
                    fg_utterance *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    if (!text || only_space(text)) {
        snprintf(err, errlen, "espeak-ng: text is empty: give the line to speak");
        return FG_EINVAL;
    }
    size_t len = strlen(text);
    if (len > FG_SPEECH_MAX_TEXT) {
        snprintf(err, errlen, "espeak-ng: text is %zu bytes long; the limit is %d (about 12 minutes of "
                 "speech): split it into several lines", len, FG_SPEECH_MAX_TEXT);
        return FG_EINVAL;
    }
    if (!voice || !*voice) voice = "en-us";
    if (rate_wpm < 80 || rate_wpm > 450 || pitch < 0 || pitch > 99) {
        snprintf(err, errlen, "espeak-ng: rate %d (80..450 words/min) or pitch %d (0..99) out of range",
                 rate_wpm, pitch);
        return FG_EINVAL;
    }
    reply r;
    int16_t *pcm;
    ev *evs;
    int rc = run_child(text, voice, rate_wpm, pitch, &r, &pcm, &evs, err, errlen);
    if (rc != FG_OK) return rc;
    size_t n = (size_t)r.nsamples, nev = (size_t)r.nevents;
    /* Speech starts from a pause (paper §IV: the mouth is neutral at t = 0
     * and opens ahead of the sound).  espeak-ng begins a line that starts
     * with a vowel or a nasal at sample 0, so such a line gets a lead-in
     * silence of LEAD_IN_S; otherwise the audio is espeak-ng's own, sample
     * for sample what `espeak-ng -w` writes. */
    size_t lead = 0;
    if (nev > 0 && evs[0].sample == 0) {
        fg_ipa_info in;
        evs[0].name[sizeof evs[0].name - 1] = 0;
        fg_ipa_classify(evs[0].name, &in);
        if (in.cls != FG_PH_PAUSE) lead = (size_t)lround(LEAD_IN_S * r.sample_rate);
    }
    snprintf(out->language, sizeof out->language, "%s", voice);
    out->sample_rate = r.sample_rate;
    out->sample_count = n + lead;
    out->samples = malloc((n + lead ? n + lead : 1) * sizeof *out->samples);
    if (!out->samples) { snprintf(err, errlen, "espeak-ng: out of memory"); rc = FG_ENOMEM; goto done; }
    for (size_t i = 0; i < lead; i++) out->samples[i] = 0.0f;
    for (size_t i = 0; i < n; i++) out->samples[lead + i] = (float)pcm[i] * (1.0f / 32768.0f);
    double sr = out->sample_rate, T = (double)(n + lead) / sr;
    int spoken = 0;
    if (lead && fg_utterance_push(out, "", 0.0, lead / sr, -1) != 0) {
        snprintf(err, errlen, "espeak-ng: out of memory");
        rc = FG_ENOMEM;
        goto done;
    }
    for (size_t i = 0; i < nev; i++) {
        evs[i].name[sizeof evs[i].name - 1] = 0;
        size_t a = (size_t)evs[i].sample, b = i + 1 < nev ? (size_t)evs[i + 1].sample : n;
        if (a > n) a = n;
        if (b > n) b = n;
        if (b < a) b = a;
        if (fg_utterance_push(out, evs[i].name, (double)(a + lead) / sr, (double)(b + lead) / sr, evs[i].word) != 0) {
            snprintf(err, errlen, "espeak-ng: out of memory");
            rc = FG_ENOMEM;
            goto done;
        }
        if (out->phonemes[out->count - 1].cls != FG_PH_PAUSE) spoken = 1;
    }
    if (!spoken) {
        snprintf(err, errlen, "espeak-ng: the text has nothing to speak (no phonemes)");
        rc = FG_EINVAL;
        goto done;
    }
    drop_voiced_pauses(out);
    rc = fg_utterance_finish(out, T, "espeak-ng", err, errlen);
done:
    free(pcm);
    free(evs);
    if (rc != FG_OK) fg_utterance_free(out);
    return rc;
}
