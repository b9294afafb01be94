/* fg_espeak_voices — is a voice name one espeak-ng accepts?  Answered
 * without loading espeak-ng, so that validating a graph stays cheap.
 *
 * What espeak_SetVoiceByName(name) accepts (espeak-ng 1.51, voices.c; the
 * tests compare this with espeak-ng itself on a list of names):
 *  1. name is cut at 59 bytes; a "+variant" suffix is removed (an unknown
 *     variant is ignored, not refused); ASCII letters are lowercased.
 *     An empty name is refused.
 *  2. A voice file: DATA/voices/NAME if that is a non-empty regular file,
 *     else DATA/lang/NAME, taken if it opens for reading (NAME cut at 39
 *     bytes; a directory opens too, so "gmw" is accepted).
 *  3. Else espeak-ng's voice list (languages, variants, MBROLA voices):
 *     the first voice whose name is NAME (ignoring case), else the last
 *     whose identifier is NAME ("gmw/en-US"), else the last whose
 *     identifier ends in "/NAME" ("en-us"); accepted if that voice loads
 *     (MBROLA voices load only with MBROLA installed).
 * The list (step 3) is the only part that needs espeak-ng: it is made
 * once by espeak-ng itself (espeak_ListVoices, and SetVoiceByName on each
 * entry to know whether it loads) and kept in the host's cache dir, with
 * the identity (device, inode, size, mtime) of the data directory, its
 * phontab, the library file, and the voices/ and lang/ folders and the
 * folders in them (adding a voice file changes its folder's mtime), and of
 * what decides whether MBROLA voices load: the mbrola program espeak-ng
 * would run (found on PATH) and the folders it takes MBROLA voice data
 * from (DATA/mbrola, /usr/share/mbrola).  A different identity remakes it.
 * The data directory is keyed by what espeak-ng looks at to find it:
 * $ESPEAK_DATA_PATH, $HOME/espeak-ng-data, then its built-in path; the key
 * also names the mbrola program's path.  A process that keeps the list
 * (an editor) re-checks the identities at most once a second. */
#define _DEFAULT_SOURCE /* d_type */
#define _POSIX_C_SOURCE 200809L
#define _XOPEN_SOURCE 700 /* realpath */
#include "fg_espeak_lib.h"
#include "fg_clock.h"
#include "fg_espeak_voices.h"
#include "fg_speech.h"
#include "fg_files.h"

#include <dirent.h>
#include <facegraph/fg_file.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define CACHE_MAGIC "facegraph espeak-ng voices 3"
/* Where espeak-ng 1.51 looks for MBROLA voice data besides DATA/mbrola. */
#define MBROLA_SHARE "/usr/share/mbrola"
/* How often a kept list's identities are compared with the file system. */
#define RECHECK_S 1.0

typedef struct voice_entry {
    int loadable;
    const char *id, *name;
} voice_entry;
/* A language espeak-ng takes for a voice ("zh"), and the voice it picks. */
typedef struct voice_alias {
    const char *lang, *id;
} voice_alias;

typedef struct voice_list {
    char *text; /* owns every string below */
    char key[1024];
    const char *data; /* espeak-ng-data directory */
    size_t count;
    voice_entry *v;
    size_t alias_count;
    voice_alias *a;
    const char **stats; /* its "stat ..." lines */
    size_t nstats;
    double checked_at; /* when they were last compared (monotonic s) */
} voice_list;

static pthread_mutex_t list_lock = PTHREAD_MUTEX_INITIALIZER;
static voice_list *kept; /* this process's list, for the current key */

static void list_free(voice_list *l) {
    if (!l) return;
    free(l->text);
    free(l->v);
    free(l->a);
    free(l->stats);
    free(l);
}

__attribute__((destructor)) static void kept_free(void) {
    list_free(kept);
    kept = NULL;
}

static int is_dir(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* What decides which data directory and library espeak-ng would use. */
static void make_key(char *key, size_t n) {
    const char *env = getenv("ESPEAK_DATA_PATH"), *home = getenv("HOME"), *lib = getenv("FG_ESPEAK_LIBRARY");
    char hd[600] = "";
    if (home && *home) {
        snprintf(hd, sizeof hd, "%s/espeak-ng-data", home);
        if (!is_dir(hd)) hd[0] = 0;
    }
    char mbrola[512];
    fg_espeak_find_program("mbrola", mbrola, sizeof mbrola);
    snprintf(key, n, "ESPEAK_DATA_PATH=%s;home=%s;lib=%s;mbrola=%s", env ? env : "", hd, lib ? lib : "", mbrola);
}

static uint64_t fnv1a(const char *s) {
    uint64_t h = 1469598103934665603ull;
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 1099511628211ull;
    return h;
}

/* "stat DEV INO SIZE MTIME_S MTIME_NS PATH\n" (zeros if it does not exist). */
static int stat_line(char *out, size_t n, const char *path) {
    struct stat st;
    memset(&st, 0, sizeof st);
    if (stat(path, &st) != 0) memset(&st, 0, sizeof st);
    return snprintf(out, n, "stat %llu %llu %lld %lld %ld %s\n", (unsigned long long)st.st_dev,
                    (unsigned long long)st.st_ino, (long long)st.st_size, (long long)st.st_mtim.tv_sec,
                    (long)st.st_mtim.tv_nsec, path);
}

/* 1 if a "stat ..." line (without its newline) still describes its file. */
static int stat_fresh(const char *line) {
    int off = 0;
    unsigned long long dev, ino;
    long long size, sec;
    long nsec;
    if (sscanf(line + 5, "%llu %llu %lld %lld %ld %n", &dev, &ino, &size, &sec, &nsec, &off) != 5 || !off) return 0;
    char now[1200], was[1200];
    stat_line(now, sizeof now, line + 5 + off);
    snprintf(was, sizeof was, "%s\n", line);
    return strcmp(now, was) == 0;
}

/* The library file the list was made with, as build() names it on the
 * third "stat" line (after the data directory and phontab), or NULL: no
 * need to load the library to know it. */
static const char *list_library(const voice_list *l) {
    int off = 0;
    unsigned long long dev, ino;
    long long size, sec;
    long nsec;
    if (l->nstats < 3 ||
        sscanf(l->stats[2] + 5, "%llu %llu %lld %lld %ld %n", &dev, &ino, &size, &sec, &nsec, &off) != 5 || !off)
        return NULL;
    const char *path = l->stats[2] + 5 + off;
    return *path == '/' ? path : NULL;
}

/* Parse the cached text in place.  check: compare every stat line with the
 * file system now.  Returns the list, or NULL (malformed, other key, stale). */
static voice_list *parse(char *text, const char *key, int check) {
    voice_list *l = calloc(1, sizeof *l);
    if (!l) return NULL;
    l->text = text;
    size_t cap = 0, stats_cap = 0, alias_cap = 0;
    int ended = 0, line_no = 0;
    for (char *line = text, *next; line && *line && !ended; line = next) {
        next = strchr(line, '\n');
        if (!next) goto bad;
        *next++ = 0;
        line_no++;
        if (line_no == 1) {
            if (strcmp(line, CACHE_MAGIC) != 0) goto bad;
        } else if (!strncmp(line, "key ", 4)) {
            if (strcmp(line + 4, key) != 0) goto bad;
            snprintf(l->key, sizeof l->key, "%s", key);
        } else if (!strncmp(line, "stat ", 5)) {
            int off = 0;
            unsigned long long dev, ino;
            long long size, sec;
            long nsec;
            if (sscanf(line + 5, "%llu %llu %lld %lld %ld %n", &dev, &ino, &size, &sec, &nsec, &off) != 5 || !off)
                goto bad;
            if (check && !stat_fresh(line)) goto bad;
            if (l->nstats == stats_cap) {
                size_t nc = stats_cap ? 2 * stats_cap : 64;
                const char **p = realloc(l->stats, nc * sizeof *p);
                if (!p) goto bad;
                l->stats = p;
                stats_cap = nc;
            }
            l->stats[l->nstats++] = line;
        } else if (!strncmp(line, "version ", 8)) {
        } else if (!strncmp(line, "data ", 5)) {
            l->data = line + 5;
        } else if (!strncmp(line, "voice ", 6)) {
            char *id = strchr(line, '\t'), *name = id ? strchr(id + 1, '\t') : NULL;
            if (!name) goto bad;
            *id++ = 0;
            *name++ = 0;
            if (l->count == cap) {
                size_t nc = cap ? 2 * cap : 256;
                voice_entry *p = realloc(l->v, nc * sizeof *p);
                if (!p) goto bad;
                l->v = p;
                cap = nc;
            }
            l->v[l->count++] = (voice_entry){atoi(line + 6) == 1, id, name};
        } else if (!strncmp(line, "alias ", 6)) {
            char *id = strchr(line, '\t');
            if (!id) goto bad;
            *id++ = 0;
            if (l->alias_count == alias_cap) {
                size_t nc = alias_cap ? 2 * alias_cap : 128;
                voice_alias *p = realloc(l->a, nc * sizeof *p);
                if (!p) goto bad;
                l->a = p;
                alias_cap = nc;
            }
            l->a[l->alias_count++] = (voice_alias){line + 6, id};
        } else if (!strcmp(line, "end")) {
            ended = 1;
        } else {
            goto bad;
        }
    }
    if (!ended || !l->data || !*l->data || !l->key[0]) goto bad;
    l->checked_at = fg_clock_mono();
    return l;
bad:
    l->text = NULL; /* the caller still owns it */
    list_free(l);
    return NULL;
}

static char *read_file(const char *path) {
    FILE *f = fg_file_fopen_read(path, NULL);
    if (!f) return NULL;
    char *buf = NULL;
    if (fseek(f, 0, SEEK_END) == 0) {
        long n = ftell(f);
        if (n > 0 && n < (1L << 24) && fseek(f, 0, SEEK_SET) == 0 && (buf = malloc((size_t)n + 1))) {
            if (fread(buf, 1, (size_t)n, f) != (size_t)n) {
                free(buf);
                buf = NULL;
            } else buf[n] = 0;
        }
    }
    fclose(f);
    return buf;
}

/* Ask espeak-ng; the text with its header and identity lines, or NULL. */
static char *build(const char *key, char *err, size_t errlen) {
    const char *lib = NULL;
    char *listing = fg_espeak_list_voices(&lib, err, errlen);
    if (!listing) return NULL;
    const char *d = strstr(listing, "\ndata ");
    char data[600] = "";
    if (d) {
        d += 6;
        size_t n = strcspn(d, "\n");
        snprintf(data, sizeof data, "%.*s", (int)(n < 599 ? n : 599), d);
    }
    char head[32768], sub[700];
    int k = snprintf(head, sizeof head, CACHE_MAGIC "\nkey %s\n", key);
    k += stat_line(head + k, sizeof head - (size_t)k, data);
    snprintf(sub, sizeof sub, "%s/phontab", data);
    k += stat_line(head + k, sizeof head - (size_t)k, sub);
    k += stat_line(head + k, sizeof head - (size_t)k, lib);
    char mbrola[512];
    if (fg_espeak_find_program("mbrola", mbrola, sizeof mbrola))
        k += stat_line(head + k, sizeof head - (size_t)k, mbrola);
    /* voices/, lang/, the MBROLA voice data folders and the folders in
     * them: a voice file added or removed changes its folder's mtime. */
    static const char *const tops[] = {"voices", "lang", "mbrola", MBROLA_SHARE};
    for (int t = 0; t < 4 && k > 0 && (size_t)k < sizeof head - 1200; t++) {
        if (tops[t][0] == '/') snprintf(sub, sizeof sub, "%s", tops[t]);
        else snprintf(sub, sizeof sub, "%s/%s", data, tops[t]);
        k += stat_line(head + k, sizeof head - (size_t)k, sub);
        DIR *d = opendir(sub);
        for (struct dirent *e; d && (e = readdir(d)) && (size_t)k < sizeof head - 1200;) {
            char p[1000];
            if (e->d_name[0] == '.') continue;
            snprintf(p, sizeof p, "%s/%s", sub, e->d_name);
            if (is_dir(p)) k += stat_line(head + k, sizeof head - (size_t)k, p);
        }
        if (d) closedir(d);
    }
    if (k <= 0 || (size_t)k >= sizeof head - 1200) {
        free(listing);
        snprintf(err, errlen, "espeak-ng: its data path is too long");
        return NULL;
    }
    size_t hn = (size_t)k, ln = strlen(listing);
    char *all = malloc(hn + ln + 1);
    if (!all) {
        free(listing);
        snprintf(err, errlen, "espeak-ng: out of memory");
        return NULL;
    }
    memcpy(all, head, hn);
    memcpy(all + hn, listing, ln + 1);
    free(listing);
    return all;
}

/* Write text to path whole (temporary file + rename, fg_files_write);
 * failures are ignored: the cache only saves time. */
static void store(const char *path, const char *text) { fg_files_write(path, text, strlen(text), 0600, 0, NULL, 0); }

/* The kept list if it is for key and still describes the file system. */
static voice_list *kept_fresh(const char *key) {
    if (!kept || strcmp(kept->key, key) != 0) return NULL;
    double t = fg_clock_mono();
    if (t - kept->checked_at < RECHECK_S) return kept;
    int fresh = 1;
    for (size_t i = 0; i < kept->nstats && fresh; i++) fresh = stat_fresh(kept->stats[i]);
    kept->checked_at = t;
    return fresh ? kept : NULL;
}

/* The list for the current key (kept, or from the cache file, or made). */
static voice_list *get_list(const char *cache_dir, char *err, size_t errlen) {
    char key[1024];
    make_key(key, sizeof key);
    if (kept_fresh(key)) return kept;
    char path[1100] = "";
    /* A cache dir too long for the name: the list is made and not kept (a
     * shortened name would be another file, in another folder). */
    if (cache_dir && *cache_dir &&
        (size_t)snprintf(path, sizeof path, "%s/espeak-voices-%016llx.txt", cache_dir,
                         (unsigned long long)fnv1a(key)) >= sizeof path)
        path[0] = 0;
    voice_list *l = NULL;
    char *text = path[0] ? read_file(path) : NULL;
    if (text && !(l = parse(text, key, 1))) free(text);
    if (!l) {
        if (!(text = build(key, err, errlen))) return NULL;
        if (path[0]) {
            fg_files_sweep_stale(cache_dir, 0);
            store(path, text);
        }
        if (!(l = parse(text, key, 0))) {
            free(text);
            snprintf(err, errlen, "espeak-ng: its voice list could not be read");
            return NULL;
        }
    }
    list_free(kept);
    kept = l;
    return l;
}

/* espeak-ng's fixed-size copies: at most cap - 1 bytes of src. */
static void copy_cut(char *dst, size_t cap, const char *src) {
    size_t n = strnlen(src, cap - 1);
    memcpy(dst, src, n);
    dst[n] = 0;
}

/* Step 2: the file espeak-ng would open as the voice (path, PATH_CAP
 * bytes), or 0. */
#define PATH_CAP 1200
static int voice_file_path(const voice_list *l, const char *name, char *path) {
    char v[40];
    copy_cut(v, sizeof v, name);
    struct stat st;
    snprintf(path, PATH_CAP, "%s/voices/%s", l->data, v);
    if (stat(path, &st) != 0 || S_ISDIR(st.st_mode) || st.st_size <= 0)
        snprintf(path, PATH_CAP, "%s/lang/%s", l->data, v);
    int fd = open(path, O_RDONLY);
    if (fd < 0) return 0;
    close(fd);
    return 1;
}

/* Step 2, and whether that voice loads. */
static int voice_file(const voice_list *l, const char *name) {
    char path[PATH_CAP];
    if (!voice_file_path(l, name, path)) return 0;
    /* An MBROLA voice file opens, but the voice does not load without MBROLA. */
    const char *rel = path + strlen(l->data) + 1;
    if (!strncmp(rel, "voices/", 7))
        for (size_t i = 0; i < l->count; i++)
            if (strcmp(l->v[i].id, rel + 7) == 0) return l->v[i].loadable;
    return 1;
}

/* Step 3: espeak-ng's SelectVoiceByName: the entry picked, or -1. */
static long voice_pick(const voice_list *l, const char *name2) {
    char name[40], last[42];
    copy_cut(name, sizeof name, name2);
    snprintf(last, sizeof last, "/%s", name);
    size_t last_len = strlen(last);
    long by_name = -1, by_id = -1, by_tail = -1;
    for (size_t i = 0; i < l->count && by_name < 0; i++) {
        const char *id = l->v[i].id;
        size_t n = strlen(id);
        if (strcasecmp(name, l->v[i].name) == 0) by_name = (long)i;
        else if (strcasecmp(name, id) == 0) by_id = (long)i;
        else if (n >= last_len && strcasecmp(last, id + n - last_len) == 0) by_tail = (long)i;
    }
    return by_name >= 0 ? by_name : by_id >= 0 ? by_id : by_tail;
}

/* Step 3, and whether that voice loads. */
static int voice_listed(const voice_list *l, const char *name) {
    long pick = voice_pick(l, name);
    return pick >= 0 && l->v[pick].loadable;
}

/* Step 4: a language, which SetVoiceByName takes when no voice has the
 * name ("zh", "zh-cmn", "pt-br"): the voice espeak-ng picked for it when
 * the list was made.  A qualifier it does not list ("en-uk") falls back to
 * the language before it, as espeak-ng scores "en-uk" against "en". */
static const char *alias_target(const voice_list *l, const char *name) {
    char lang[60];
    copy_cut(lang, sizeof lang, name);
    for (;;) {
        for (size_t i = 0; i < l->alias_count; i++)
            if (strcasecmp(l->a[i].lang, lang) == 0) return l->a[i].id;
        char *dash = strrchr(lang, '-');
        if (!dash || dash == lang) return NULL;
        *dash = 0;
    }
}

/* The name as SetVoiceByName compares it (step 1) into name[60]; the
 * variant after '+' (or "") into variant[40]. */
static void normalize(const char *voice, char *name, char *variant) {
    copy_cut(name, 60, voice);
    variant[0] = 0;
    char *plus = strchr(name, '+');
    if (plus) {
        copy_cut(variant, 40, plus + 1);
        *plus = 0;
    }
    for (char *c = name; *c; c++)
        if (*c >= 'A' && *c <= 'Z') *c = (char)(*c - 'A' + 'a');
}

/* ---- Voice names that stay where voices live ----------------------- */

#define VOICE_MAX 59      /* SetVoiceByName keeps 59 bytes of the name */
#define VOICE_NAME_MAX 39 /* and opens the voice file with at most 39 of them */
#define VARIANT_MAX 36    /* "!v/" + the variant must fit its 40-byte buffer */

int fg_espeak_voice_name_ok(const char *voice, char *err, size_t errlen) {
    size_t len = strlen(voice);
    const char *plus = strchr(voice, '+');
    size_t name_len = plus ? (size_t)(plus - voice) : len;
    const char *why = NULL;
    for (const char *c = voice; *c && !why; c++)
        if ((unsigned char)*c < 0x20 || *c == 0x7f) why = "has a control character";
    if (!why && len > VOICE_MAX) why = "is longer than 59 bytes";
    if (!why && name_len > VOICE_NAME_MAX) why = "has a name longer than 39 bytes";
    if (!why && plus && strlen(plus + 1) > VARIANT_MAX) why = "has a variant longer than 36 bytes";
    /* Each part of a voice file's name ("gmw/en-US") is a plain name: no
     * "..", no hidden file, no absolute path. */
    for (size_t i = 0; i < name_len && !why; i++) {
        int starts = i == 0 || voice[i - 1] == '/';
        if (starts && voice[i] == '/') why = i ? "has an empty part" : "starts with '/'";
        else if (starts && voice[i] == '.') why = "has a part that starts with '.'";
    }
    if (!why && name_len && voice[name_len - 1] == '/') why = "has an empty part";
    if (!why && plus && strchr(plus + 1, '/')) why = "has a '/' in its variant";
    if (!why && plus && plus[1] == '.') why = "has a variant that starts with '.'";
    if (!why) return FG_OK;
    if (!strcmp(why, "has a control character")) snprintf(err, errlen, "espeak-ng: the voice %s", why);
    else
        snprintf(err, errlen,
                 "espeak-ng: voice \"%s\" %s (give a voice or language, a voice file like gmw/en-US, "
                 "and optionally +variant)",
                 voice, why);
    return FG_EINVAL;
}

/* The file LoadVoice opens for name ("NAME" or "!v/VARIANT"): DATA/voices/NAME
 * if that is a non-empty regular file, else DATA/lang/NAME; its top folder
 * (DATA/voices or DATA/lang, with "/!v" for a variant) into top. */
static void load_voice_path(const char *data, const char *name, char *path, size_t n, char *top, size_t tn) {
    struct stat st;
    const char *sub = strncmp(name, "!v/", 3) == 0 ? "/!v" : "";
    snprintf(path, n, "%s/voices/%s", data, name);
    snprintf(top, tn, "%s/voices%s", data, sub);
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size <= 0) {
        snprintf(path, n, "%s/lang/%s", data, name);
        snprintf(top, tn, "%s/lang%s", data, sub);
    }
}

/* The voice file espeak-ng's ExtractVoiceVariantName makes of a variant
 * into out[48]: "!v/NAME", or for a number N "!v/mN" (N < 10) or
 * "!v/f(N-10)"; "" for none (0). */
static void variant_file(const char *variant, char *out) {
    out[0] = 0;
    if (!(variant[0] >= '0' && variant[0] <= '9')) {
        if (variant[0]) snprintf(out, 48, "!v/%s", variant);
        return;
    }
    long n = strtol(variant, NULL, 10);
    if (n > 0 && n < 10) snprintf(out, 48, "!v/m%ld", n);
    else if (n >= 10) snprintf(out, 48, "!v/f%ld", n - 10);
}

/* FG_OK if path does not exist or resolves (symlinks followed) to a file
 * below the physical place of top. */
static int resolves_below(const char *path, const char *top) {
    struct stat st;
    if (lstat(path, &st) != 0 && (errno == ENOENT || errno == ENOTDIR)) return FG_OK;
    char *rp = realpath(path, NULL), *rt = realpath(top, NULL);
    size_t k = rt ? strlen(rt) : 0;
    int ok = rp && rt && strncmp(rp, rt, k) == 0 && rp[k] == '/';
    free(rp);
    free(rt);
    return ok ? FG_OK : FG_EINVAL;
}

int fg_espeak_voice_inside(const char *data, const char *voice, char *err, size_t errlen) {
    if (fg_espeak_voice_name_ok(voice, err, errlen) != FG_OK) return FG_EINVAL;
    if (!data || !*data) return FG_OK; /* espeak-ng has no data: it opens nothing */
    char name[60], variant[40], file[PATH_CAP], top[PATH_CAP];
    normalize(voice, name, variant);
    int bad = 0;
    if (name[0]) {
        load_voice_path(data, name, file, sizeof file, top, sizeof top);
        bad = resolves_below(file, top) != FG_OK;
    }
    char v[48];
    variant_file(variant, v);
    if (!bad && v[0]) {
        load_voice_path(data, v, file, sizeof file, top, sizeof top);
        bad = resolves_below(file, top) != FG_OK;
    }
    if (!bad) return FG_OK;
    snprintf(err, errlen, "espeak-ng: voice \"%s\" names %s, which leads outside %s", voice, file, top);
    return FG_EINVAL;
}

/* Call fn on path if it is a regular file. */
static void report_file(const char *path, void (*fn)(void *ctx, const char *path), void *ctx) {
    struct stat st;
    if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) fn(ctx, path);
}

/* Every DATA/<lang>_dict: a line may switch to another language's
 * dictionary for the words its own marks as foreign. */
static void report_dictionaries(const char *data, void (*fn)(void *ctx, const char *path), void *ctx) {
    DIR *d = opendir(data);
    for (struct dirent *e; d && (e = readdir(d));) {
        size_t n = strlen(e->d_name);
        if (e->d_name[0] == '.' || n <= 5 || strcmp(e->d_name + n - 5, "_dict") != 0) continue;
        char path[PATH_CAP];
        snprintf(path, sizeof path, "%s/%s", data, e->d_name);
        /* Some 120 files: the listing's type spares a stat per regular one. */
        if (e->d_type == DT_REG) fn(ctx, path);
        else if (e->d_type == DT_LNK || e->d_type == DT_UNKNOWN) report_file(path, fn, ctx);
    }
    if (d) closedir(d);
}

/* Unless $ESPEAK_DATA_PATH names a directory, espeak-ng takes
 * $HOME/espeak-ng-data when it exists: its appearing changes the data. */
static void report_home_data(void (*fn)(void *ctx, const char *path), void *ctx) {
    const char *home = getenv("HOME");
    if (!home || !*home) return;
    char path[PATH_CAP];
    snprintf(path, sizeof path, "%s/espeak-ng-data", home);
    fn(ctx, path);
}

/* An MBROLA voice: the mbrola program and what its voice file's
 * "mbrola VOICE PHTRANS" line makes espeak-ng read: the voice data from
 * DATA/mbrola/VOICE, else MBROLA_SHARE/VOICE, else MBROLA_SHARE/VOICE/VOICE
 * (all three named: one appearing changes which is read), and
 * DATA/mbrola_ph/PHTRANS. */
static void report_mbrola(const char *data, const char *voice_file, void (*fn)(void *ctx, const char *path),
                          void *ctx) {
    char path[PATH_CAP], line[256], mb[64] = "", ph[64] = "";
    if (fg_espeak_find_program("mbrola", path, sizeof path)) fn(ctx, path);
    FILE *f = fopen(voice_file, "r");
    while (f && !mb[0] && fgets(line, sizeof line, f))
        if (sscanf(line, " mbrola %63s %63s", mb, ph) != 2 || strchr(mb, '/') || strchr(ph, '/')) mb[0] = 0;
    if (f) fclose(f);
    if (!mb[0]) return;
    snprintf(path, sizeof path, "%s/mbrola/%s", data, mb);
    fn(ctx, path);
    snprintf(path, sizeof path, "%s/%s", MBROLA_SHARE, mb);
    fn(ctx, path);
    snprintf(path, sizeof path, "%s/%s/%s", MBROLA_SHARE, mb, mb);
    fn(ctx, path);
    snprintf(path, sizeof path, "%s/mbrola_ph/%s", data, ph);
    fn(ctx, path);
}

void fg_espeak_voice_env(const char *voice, void (*fn)(void *ctx, const char *name), void *ctx) {
    static const char *const always[] = {"ESPEAK_DATA_PATH", "HOME", "FG_ESPEAK_LIBRARY"};
    for (int i = 0; i < 3; i++) fn(ctx, always[i]);
    /* espeak-ng runs the mbrola program it finds on PATH for MBROLA voices;
     * their names and files all hold "mb" (mb-en1, mb/mb-en1,
     * english-mb-en1): naming PATH for a few others costs nothing. */
    if (voice && strstr(voice, "mb")) fn(ctx, "PATH");
}

int fg_espeak_voice_files(const char *voice, const char *cache_dir, void (*fn)(void *ctx, const char *path),
                          void *ctx) {
    if (!voice || !*voice) return FG_EINVAL;
    char name[60], variant[40], err[512];
    if (fg_espeak_voice_name_ok(voice, err, sizeof err) != FG_OK) return FG_EINVAL;
    normalize(voice, name, variant);
    pthread_mutex_lock(&list_lock);
    voice_list *l = get_list(cache_dir, err, sizeof err);
    if (!l || fg_espeak_voice_inside(l->data, voice, err, sizeof err) != FG_OK) {
        pthread_mutex_unlock(&list_lock);
        return l ? FG_EINVAL : FG_EINTERNAL;
    }
    char path[PATH_CAP];
    const char *lib = list_library(l);
    const fg_espeak_api *es = lib ? NULL : fg_espeak_lib(err, sizeof err);
    if (lib) fn(ctx, lib);
    else if (es && es->path[0]) fn(ctx, es->path);
    static const char *const tables[] = {"phontab", "phondata", "phonindex", "intonations"};
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/%s", l->data, tables[i]);
        report_file(path, fn, ctx);
    }
    report_dictionaries(l->data, fn, ctx);
    report_home_data(fn, ctx);
    int found = name[0] && voice_file_path(l, name, path);
    if (!found && name[0]) {
        long pick = voice_pick(l, name);
        const char *alias = pick < 0 ? alias_target(l, name) : NULL;
        if (alias) pick = voice_pick(l, alias);
        if (pick >= 0) {
            struct stat st;
            snprintf(path, sizeof path, "%s/voices/%s", l->data, l->v[pick].id);
            if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
                snprintf(path, sizeof path, "%s/lang/%s", l->data, l->v[pick].id);
            found = 1;
        }
    }
    if (found) report_file(path, fn, ctx);
    if (found && strstr(path, "/voices/mb/")) report_mbrola(l->data, path, fn, ctx);
    char v[48], top[PATH_CAP];
    variant_file(variant, v);
    if (v[0]) {
        load_voice_path(l->data, v, path, sizeof path, top, sizeof top);
        report_file(path, fn, ctx);
    }
    pthread_mutex_unlock(&list_lock);
    return FG_OK;
}

/* What SetVoiceByName accepts but espeak-ng cannot speak: a variant
 * alone ("klatt", "!v/Alex": a variant file has no language, and
 * synthesis crashes or differs run to run) and a folder of voices
 * ("gmw", opened as if it were a voice file). */
enum { A_VOICE, A_VARIANT, A_FOLDER };
static int not_a_voice(const voice_list *l, const char *name) {
    char path[PATH_CAP];
    if (voice_file_path(l, name, path)) {
        struct stat st;
        if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) return A_FOLDER;
        return strncmp(path + strlen(l->data), "/voices/!v/", 11) == 0 ? A_VARIANT : A_VOICE;
    }
    long pick = voice_pick(l, name);
    return pick >= 0 && strncmp(l->v[pick].id, "!v/", 3) == 0 ? A_VARIANT : A_VOICE;
}

int fg_espeak_voice_known(const char *voice, const char *cache_dir, char *err, size_t errlen) {
    if (!voice || !*voice) {
        snprintf(err, errlen, "espeak-ng: the voice is empty (e.g. \"en-us\")");
        return FG_EINVAL;
    }
    if (fg_espeak_voice_name_ok(voice, err, errlen) != FG_OK) return FG_EINVAL;
    char name[60], variant[40];
    normalize(voice, name, variant);
    pthread_mutex_lock(&list_lock);
    int rc = FG_OK, outside = 0, kind = A_VOICE;
    voice_list *l = get_list(cache_dir, err, errlen);
    if (!l) rc = FG_EINTERNAL;
    else if ((outside = fg_espeak_voice_inside(l->data, voice, err, errlen) != FG_OK)) rc = FG_EINVAL;
    else if (!name[0] || !(voice_file(l, name) || voice_listed(l, name) || alias_target(l, name))) rc = FG_EINVAL;
    else if ((kind = not_a_voice(l, name)) != A_VOICE) rc = FG_EINVAL;
    pthread_mutex_unlock(&list_lock);
    char base[60]; /* the variant as given, without its folder or its own '+' */
    copy_cut(base, sizeof base, strrchr(voice, '/') ? strrchr(voice, '/') + 1 : voice);
    base[strcspn(base, "+")] = 0;
    if (kind == A_VARIANT)
        snprintf(err, errlen, "espeak-ng: \"%s\" is a voice variant, not a voice: put it after one (e.g. \"en-us+%s\")",
                 voice, base);
    else if (kind == A_FOLDER)
        snprintf(err, errlen,
                 "espeak-ng: \"%s\" is a folder of voices, not a voice: name one of them (`espeak-ng --voices` "
                 "lists them)",
                 voice);
    else if (rc == FG_EINVAL && !outside)
        snprintf(err, errlen,
                 "espeak-ng: unknown voice \"%s\" (try \"en-us\", \"en\", \"de\", \"es\"; "
                 "`espeak-ng --voices` lists them)",
                 voice);
    return rc;
}

/* ---- The voice file a name loads, for the synthesis process ------- */

/* Step 4 as espeak-ng answered it for exactly this language. */
static const char *alias_exact(const voice_list *l, const char *lang) {
    for (size_t i = 0; i < l->alias_count; i++)
        if (strcmp(l->a[i].lang, lang) == 0) return l->a[i].id;
    return NULL;
}

int fg_espeak_voice_file_of(const char *voice, char *id, size_t n) {
    char name[60], variant[40], key[1024], path[PATH_CAP], err[256];
    if (n) id[0] = 0;
    if (!voice || !*voice || fg_espeak_voice_name_ok(voice, err, sizeof err) != FG_OK) return 0;
    normalize(voice, name, variant);
    if (!name[0]) return 0;
    make_key(key, sizeof key);
    pthread_mutex_lock(&list_lock);
    const voice_list *l = kept_fresh(key);
    const char *found = NULL;
    /* A name that opens as a voice file (step 2) SetVoiceByName loads
     * without its list; a listed voice that does not load it refuses. */
    if (l && !voice_file_path(l, name, path)) {
        long pick = voice_pick(l, name);
        if (pick >= 0) found = l->v[pick].loadable ? l->v[pick].id : NULL;
        else if (!strchr(voice, '+')) found = alias_exact(l, voice);
    }
    /* MBROLA voices load more than their file (the mbrola program).  A
     * variant file taken for a voice sets no language: what espeak-ng
     * says then depends on memory it never set (its own program crashes),
     * so there is nothing the same to give. */
    int ok = found && strncmp(found, "mb/", 3) != 0 && strncmp(found, "!v/", 3) != 0 && !strchr(found, '+') &&
             strlen(found) < n;
    if (ok) memcpy(id, found, strlen(found) + 1);
    pthread_mutex_unlock(&list_lock);
    return ok;
}
