#define _GNU_SOURCE /* F_SETPIPE_SZ, pipe2 */
#include "fg_video.h"
#include "fg_wav.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

int fg_video_find_program(const char *name, char *out, size_t out_size) {
    const char *path = getenv("PATH");
    if (!path || !*path) return -1;
    while (*path) {
        const char *end = strchr(path, ':');
        size_t len = end ? (size_t)(end - path) : strlen(path);
        if (len > 0 && (size_t)snprintf(out, out_size, "%.*s/%s", (int)len, path, name) < out_size) {
            struct stat st;
            if (stat(out, &st) == 0 && S_ISREG(st.st_mode) && access(out, X_OK) == 0) return 0;
        }
        path += len;
        if (*path == ':') path++;
    }
    out[0] = 0;
    return -1;
}

/* ---- the pipe writer thread: a ring of frames --------------------------- */

/* Frames the renderer may run ahead of ffmpeg.  x264 takes its input in
 * bursts (lookahead, frame threads): with only two buffers the renderer
 * idles while ffmpeg is busy and ffmpeg then waits for the renderer. */
#define RING 8
/* ... but no more than this much memory for them (at least two frames). */
#define RING_BYTES ((size_t)64 << 20)

typedef struct pipe_writer {
    int fd;
    size_t frame_bytes;
    size_t ring; /* buffers in use, 2..RING                         */
    uint8_t *buf[RING];
    int full[RING]; /* buffer holds a frame not yet written            */
    int done;       /* producer finished (or gave up)                  */
    int err;        /* errno of a failed write; EPIPE: ffmpeg quit     */
    pthread_mutex_t mu;
    pthread_cond_t cv;
} pipe_writer;

static int write_all(int fd, const uint8_t *p, size_t n) {
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static void *writer_main(void *arg) {
    pipe_writer *pw = arg;
    /* A write to a pipe whose reader died raises SIGPIPE, which would kill
     * the whole runner: block it here and get EPIPE instead. */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &set, NULL);
    for (size_t i = 0;; i = (i + 1) % pw->ring) {
        pthread_mutex_lock(&pw->mu);
        while (!pw->full[i] && !pw->done) pthread_cond_wait(&pw->cv, &pw->mu);
        int have = pw->full[i];
        pthread_mutex_unlock(&pw->mu);
        if (!have) break;
        int e = write_all(pw->fd, pw->buf[i], pw->frame_bytes);
        pthread_mutex_lock(&pw->mu);
        pw->full[i] = 0;
        if (e) {
            pw->err = e;
            pw->done = 1;
        }
        pthread_cond_broadcast(&pw->cv);
        pthread_mutex_unlock(&pw->mu);
        if (e) break;
    }
    /* Consume a SIGPIPE left pending on this thread. */
    struct timespec zero = {0, 0};
    while (sigtimedwait(&set, NULL, &zero) > 0) {}
    return NULL;
}

/* The last non-empty line of ffmpeg's log (its stderr, an unnamed file),
 * or the line naming a full disk when there is one: ffmpeg's last line
 * then only says that the output could not be set up. */
static void log_tail(int log_fd, char *out, size_t out_size) {
    out[0] = 0;
    char buf[4096];
    off_t end = log_fd >= 0 ? lseek(log_fd, 0, SEEK_END) : -1;
    if (end <= 0) return;
    off_t from = end > (off_t)sizeof buf - 1 ? end - (off_t)sizeof buf + 1 : 0;
    ssize_t n = pread(log_fd, buf, (size_t)(end - from), from);
    if (n <= 0) return;
    buf[n] = 0;
    while (n > 0 && (buf[n - 1] == '\n' || buf[n - 1] == '\r' || buf[n - 1] == ' ')) buf[--n] = 0;
    const char *line = strrchr(buf, '\n');
    line = line ? line + 1 : buf;
    const char *full = strstr(buf, strerror(ENOSPC));
    if (full) {
        while (full > buf && full[-1] != '\n') full--;
        line = full;
    }
    size_t len = strcspn(line, "\r\n");
    len = len < out_size - 1 ? len : out_size - 1;
    memcpy(out, line, len);
    out[len] = 0;
}

/* A scratch file with no name (O_TMPFILE, else a name removed at once) in
 * $TMPDIR: a kill, even -9, leaves nothing of it behind.  ffmpeg reaches
 * it as /proc/self/fd/N. */
static int scratch_file(void) {
    const char *dir = getenv("TMPDIR");
    if (!dir || !*dir) dir = "/tmp";
    int fd = open(dir, O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
    if (fd >= 0 || (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL)) return fd;
    char name[PATH_MAX];
    if ((size_t)snprintf(name, sizeof name, "%s/.fg-video-XXXXXX", dir) >= sizeof name) return -1;
    fd = mkostemp(name, O_CLOEXEC);
    if (fd >= 0) unlink(name);
    return fd;
}

static pid_t spawn_ffmpeg(const char *exe, char *const argv[], int in_fd, int log_fd, const int *keep,
                          size_t keep_count) {
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid != 0) return pid; /* parent, or -1 */
    /* Child: only async-signal-safe calls until exec.  It dies with the
     * runner, however the runner ends. */
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(126);
    int devnull = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (dup2(in_fd, 0) < 0 || (log_fd >= 0 && dup2(log_fd, 2) < 0) || (devnull >= 0 && dup2(devnull, 1) < 0))
        _exit(126);
    for (size_t i = 0; i < keep_count; i++)
        if (keep[i] >= 0 && fcntl(keep[i], F_SETFD, 0) < 0) _exit(126);
    execv(exe, argv);
    _exit(127);
}

int fg_video_encode(const char *path, const fg_video_opts *o, fg_video_frame_fn frame, void *frame_ctx,
                    fg_video_progress_fn progress, void *progress_ctx, char *err, size_t err_size) {
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        snprintf(err, err_size, "%s: cannot create the file: %s", path, strerror(errno));
        return FG_VIDEO_EIO;
    }
    int rc = fg_video_encode_fd(fd, path, o, frame, frame_ctx, progress, progress_ctx, err, err_size);
    if (close(fd) != 0 && rc == FG_VIDEO_OK) {
        snprintf(err, err_size, "%s: cannot write the file: %s", path, strerror(errno));
        rc = FG_VIDEO_EIO;
    }
    if (rc != FG_VIDEO_OK) unlink(path); /* no empty or half-written MP4 */
    return rc;
}

int fg_video_encode_fd(int out_fd, const char *path, const fg_video_opts *o, fg_video_frame_fn frame, void *frame_ctx,
                       fg_video_progress_fn progress, void *progress_ctx, char *err, size_t err_size) {
    if (o->frames == 0) {
        snprintf(err, err_size, "%s: the motion has no frames (zero-length clip)", path);
        return FG_VIDEO_EINVAL;
    }
    if (o->width < 2 || o->height < 2 || o->width % 2 || o->height % 2) {
        snprintf(err, err_size, "%s: width and height must be even and >= 2 for yuv420p, got %dx%d", path, o->width,
                 o->height);
        return FG_VIDEO_EINVAL;
    }
    if (!(o->fps > 0) || o->fps > 1000) {
        snprintf(err, err_size, "%s: bad frame rate %g fps", path, o->fps);
        return FG_VIDEO_EINVAL;
    }
    char exe[PATH_MAX];
    if (fg_video_find_program("ffmpeg", exe, sizeof exe) != 0) {
        snprintf(err, err_size,
                 "%s: ffmpeg not found on PATH (it encodes the MP4; install the Debian package "
                 "'ffmpeg' or put the ffmpeg program on PATH)",
                 path);
        return FG_VIDEO_ENOFFMPEG;
    }

    int rc = FG_VIDEO_OK;
    int wav_fd = -1, log_fd = scratch_file();
    char wav[64], out[64];
    snprintf(out, sizeof out, "file:/proc/self/fd/%d", out_fd);
    pipe_writer pw = {.fd = -1};
    pw.frame_bytes = (size_t)o->width * (size_t)o->height * 3;
    pw.ring = RING_BYTES / pw.frame_bytes;
    pw.ring = pw.ring < 2 ? 2 : pw.ring > RING ? RING : pw.ring;
    int have_bufs = 1;
    for (size_t b = 0; b < pw.ring; b++) have_bufs &= (pw.buf[b] = malloc(pw.frame_bytes)) != NULL;
    int fds[2] = {-1, -1};
    pid_t pid = -1;
    int thread_started = 0, have_wav = 0;
    pthread_t th;
    if (!have_bufs) {
        snprintf(err, err_size, "%s: out of memory for %dx%d frames", path, o->width, o->height);
        rc = FG_VIDEO_EIO;
        goto done;
    }
    if (log_fd < 0) {
        snprintf(err, err_size, "%s: cannot create a scratch file for ffmpeg's log: %s", path, strerror(errno));
        rc = FG_VIDEO_EIO;
        goto done;
    }
    if (o->audio && o->audio_count > 0) {
        if ((wav_fd = scratch_file()) < 0) {
            snprintf(err, err_size, "%s: cannot create a scratch file for the audio: %s", path, strerror(errno));
            rc = FG_VIDEO_EIO;
            goto done;
        }
        if (fg_wav_write_fd(wav_fd, path, o->audio, o->audio_count, o->audio_rate, FG_WAV_FLOAT, err, err_size) != 0) {
            rc = FG_VIDEO_EIO;
            goto done;
        }
        snprintf(wav, sizeof wav, "file:/proc/self/fd/%d", wav_fd);
        have_wav = 1;
    }

    char size[32], fps[32], crf[16];
    snprintf(size, sizeof size, "%dx%d", o->width, o->height);
    snprintf(fps, sizeof fps, "%.9g", o->fps);
    snprintf(crf, sizeof crf, "%d", o->crf);
    const char *argv[48];
    int a = 0;
    const char *head[] = {"ffmpeg",   "-hide_banner", "-nostdin",    "-loglevel", "error",      "-y", "-f", "rawvideo",
                          "-pix_fmt", "rgb24",        "-video_size", size,        "-framerate", fps,  "-i", "pipe:0"};
    for (size_t i = 0; i < sizeof head / sizeof *head; i++) argv[a++] = head[i];
    if (have_wav) {
        argv[a++] = "-i";
        argv[a++] = wav;
    }
    const char *mid[] = {"-map", "0:v:0", "-c:v",     "libx264", "-preset", o->preset ? o->preset : "medium",
                         "-crf", crf,     "-pix_fmt", "yuv420p"};
    for (size_t i = 0; i < sizeof mid / sizeof *mid; i++) argv[a++] = mid[i];
    if (have_wav) {
        const char *au[] = {"-map", "1:a:0", "-c:a", "aac", "-b:a", "128k"};
        for (size_t i = 0; i < sizeof au / sizeof *au; i++) argv[a++] = au[i];
    }
    const char *tail[] = {"-movflags", "+faststart", "-f", "mp4", out, NULL};
    for (size_t i = 0; i < sizeof tail / sizeof *tail; i++) argv[a++] = tail[i];

    if (pipe2(fds, O_CLOEXEC) != 0) {
        snprintf(err, err_size, "%s: cannot create a pipe to ffmpeg: %s", path, strerror(errno));
        rc = FG_VIDEO_EIO;
        goto done;
    }
    /* A bigger pipe lets one frame's write finish while ffmpeg is busy. */
    (void)fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);
    const int keep[] = {out_fd, wav_fd};
    pid = spawn_ffmpeg(exe, (char *const *)argv, fds[0], log_fd, keep, 2);
    close(fds[0]);
    fds[0] = -1;
    if (pid < 0) {
        snprintf(err, err_size, "%s: cannot start ffmpeg: %s", path, strerror(errno));
        rc = FG_VIDEO_EIO;
        goto done;
    }
    pw.fd = fds[1];
    pthread_mutex_init(&pw.mu, NULL);
    pthread_cond_init(&pw.cv, NULL);
    if (pthread_create(&th, NULL, writer_main, &pw) != 0) {
        snprintf(err, err_size, "%s: cannot start the writer thread", path);
        rc = FG_VIDEO_EIO;
        goto stop;
    }
    thread_started = 1;

    for (size_t f = 0; f < o->frames; f++) {
        size_t i = f % pw.ring;
        pthread_mutex_lock(&pw.mu);
        while (pw.full[i] && !pw.done) pthread_cond_wait(&pw.cv, &pw.mu);
        int dead = pw.done;
        pthread_mutex_unlock(&pw.mu);
        if (dead) break; /* ffmpeg stopped reading: its log says why */
        if (frame(frame_ctx, f, pw.buf[i], err, err_size) != 0) {
            rc = FG_VIDEO_EFRAME;
            break;
        }
        pthread_mutex_lock(&pw.mu);
        pw.full[i] = 1;
        pthread_cond_broadcast(&pw.cv);
        pthread_mutex_unlock(&pw.mu);
        if (progress && progress(progress_ctx, (double)(f + 1) / (double)o->frames)) {
            snprintf(err, err_size, "%s: cancelled", path);
            rc = FG_VIDEO_ECANCELED;
            break;
        }
    }

stop:
    if (thread_started) {
        pthread_mutex_lock(&pw.mu);
        pw.done = 1;
        pthread_cond_broadcast(&pw.cv);
        pthread_mutex_unlock(&pw.mu);
        pthread_join(th, NULL);
    }
    if (rc != FG_VIDEO_OK && pid > 0) kill(pid, SIGTERM); /* no half-finished MP4 */
    close(fds[1]);
    fds[1] = -1;
    if (pid > 0) {
        int status = 0;
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
        int ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (rc == FG_VIDEO_OK && (!ok || pw.err)) {
            char last[400];
            log_tail(log_fd, last, sizeof last);
            if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
                snprintf(last, sizeof last, "could not execute %.300s", exe);
            snprintf(err, err_size, "%s: ffmpeg failed (%s%d): %s", path, WIFEXITED(status) ? "exit " : "signal ",
                     WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status), last[0] ? last : "no message");
            rc = FG_VIDEO_EIO;
        }
    }
    if (thread_started) {
        pthread_mutex_destroy(&pw.mu);
        pthread_cond_destroy(&pw.cv);
    }

done:
    if (fds[0] >= 0) close(fds[0]);
    if (fds[1] >= 0) close(fds[1]);
    if (wav_fd >= 0) close(wav_fd);
    if (log_fd >= 0) close(log_fd);
    for (size_t b = 0; b < RING; b++) free(pw.buf[b]);
    return rc;
}
