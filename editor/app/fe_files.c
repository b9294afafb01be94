/* fe_files.c — open, save, recent files, the path prompt, questions. */
#define _XOPEN_SOURCE 700
#include "fe_files.h"
#include "fg_files.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fe_canvas.h"
#include "fe_doc.h"
#include "fe_history.h"
#include "fe_recovery.h"
#include "fe_selection.h"
#include "fe_ui.h"

#define RECENT_MAX 10

enum prompt_kind { PROMPT_NONE, PROMPT_OPEN, PROMPT_SAVE_AS };

struct fe_files {
    char *recent[RECENT_MAX];
    size_t recent_count;
    enum prompt_kind prompt;
    char typed[1024];
    int recent_chosen;            /* -1: none                            */
    enum fe_files_action pending; /* the question up, FE_ACT_NONE: none   */
    char *pending_path;
    char *recovery_path; /* FE_ACT_RESTORE: the file offered     */
    int discard_pressed; /* D pressed while the question is up   */
};

/* ---- recent files -------------------------------------------------- */

char *fe_files_recent_path(void) {
    const char *xdg = getenv("XDG_CONFIG_HOME"), *home = getenv("HOME");
    if (xdg && xdg[0]) return fg_strfmt("%s/facegraph/recent", xdg);
    if (home && home[0]) return fg_strfmt("%s/.config/facegraph/recent", home);
    return NULL;
}

static void recent_load(struct fe_files *f) {
    char *path = fe_files_recent_path();
    FILE *in = path ? fopen(path, "r") : NULL;
    char line[4096];
    while (in && f->recent_count < RECENT_MAX && fgets(line, sizeof line, in)) {
        line[strcspn(line, "\n")] = 0;
        if (line[0]) f->recent[f->recent_count++] = fg_strdup(line);
    }
    if (in) fclose(in);
    free(path);
}

static int make_parents(char *path) {
    for (char *s = strchr(path + 1, '/'); s; s = strchr(s + 1, '/')) {
        *s = 0;
        int rc = mkdir(path, 0755);
        *s = '/';
        if (rc != 0 && errno != EEXIST) return -1;
    }
    return 0;
}

/* Written to a temp file and renamed, like every file the editor saves. */
static void recent_store(const struct fe_files *f) {
    char *path = fe_files_recent_path();
    fg_files_out out;
    if (!path || make_parents(path) != 0 || fg_files_begin(&out, path, 0666, NULL, 0) != 0) goto done;
    for (size_t i = 0; i < f->recent_count; i++) fprintf(out.f, "%s\n", f->recent[i]);
    fg_files_commit(&out, 0, NULL, 0);
done:
    free(path);
}

static void recent_add(struct fe_files *f, const char *path) {
    char *abs = realpath(path, NULL);
    if (!abs) return;
    for (size_t i = 0; i < f->recent_count; i++)
        if (!strcmp(f->recent[i], abs)) {
            free(f->recent[i]);
            memmove(&f->recent[i], &f->recent[i + 1], (f->recent_count - i - 1) * sizeof *f->recent);
            f->recent_count--;
            break;
        }
    if (f->recent_count == RECENT_MAX) free(f->recent[--f->recent_count]);
    memmove(&f->recent[1], &f->recent[0], f->recent_count * sizeof *f->recent);
    f->recent[0] = abs;
    f->recent_count++;
    recent_store(f);
}

size_t fe_files_recent_count(const fe_app *app) { return app->files->recent_count; }
const char *fe_files_recent(const fe_app *app, size_t i) {
    return i < app->files->recent_count ? app->files->recent[i] : NULL;
}

struct fe_files *fe_files_new(void) {
    struct fe_files *f = calloc(1, sizeof *f);
    if (f) recent_load(f);
    return f;
}

void fe_files_free(struct fe_files *f) {
    if (!f) return;
    for (size_t i = 0; i < f->recent_count; i++) free(f->recent[i]);
    free(f->pending_path);
    free(f->recovery_path);
    free(f);
}

/* ---- the document -------------------------------------------------- */

void fe_files_update_title(fe_app *app) {
    const char *path = fe_doc_path(app->doc), *slash = path ? strrchr(path, '/') : NULL;
    char title[600];
    snprintf(title, sizeof title, "%s%s — facegraph-editor", fe_doc_modified(app->doc) ? "*" : "",
             path ? (slash ? slash + 1 : path) : "untitled");
    SDL_SetWindowTitle(app->window, title);
}

/* Put the saved view (points) on screen (pixels), or frame the graph. */
static void show_doc_view(fe_app *app) {
    fe_view v;
    if (fe_doc_view(app->doc, &v) == 0 && v.zoom > 0) {
        app->view.origin = (fe_vec2){(float)v.x, (float)v.y};
        app->view.zoom = (float)v.zoom * app->scale;
        if (app->view.zoom < FE_VIEW_ZOOM_MIN || app->view.zoom > FE_VIEW_ZOOM_MAX) fe_canvas_frame_all(app);
    } else if (fe_doc_node_count(app->doc)) {
        fe_canvas_frame_all(app);
    } else {
        app->view.origin = (fe_vec2){0, 0};
        app->view.zoom = app->scale;
    }
}

static void replace_doc(fe_app *app, fe_doc *doc) {
    fe_canvas_reset(app);
    fe_doc_free(app->doc);
    app->doc = doc;
    fe_history_clear(app->history);
    fe_selection_clear(app->selection);
    app->validated_revision = UINT64_MAX;
    app->submitted_revision = UINT64_MAX;
    show_doc_view(app);
    fe_files_update_title(app);
}

static void say_diags(fe_app *app, const char *what, const fg_diags *d) {
    char *first = d->count ? fg_diag_format(&d->items[0]) : NULL;
    fe_app_status(app, 12, "%s: %s", what, first ? first : "failed");
    free(first);
}

int fe_files_open(fe_app *app, const char *path, int startup) {
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(app->reg, path, &d);
    fg_diags_clear(&app->open_errors);
    for (size_t i = 0; i < d.count; i++)
        fg_diags_add(&app->open_errors, d.items[i].file, d.items[i].line, d.items[i].col, d.items[i].path, "%s",
                     d.items[i].msg);
    if (!doc) {
        say_diags(app, "cannot open", &d);
        if (startup) replace_doc(app, fe_doc_new(app->reg));
        app->validated_revision = UINT64_MAX;
        fg_diags_free(&d);
        return -1;
    }
    replace_doc(app, doc);
    recent_add(app->files, path);
    size_t missing = 0;
    for (size_t i = 0; i < fe_doc_node_count(doc); i++)
        missing += fe_doc_node_missing(doc, fe_doc_node_id(doc, i)) != NULL;
    if (missing)
        fe_app_status(app, 12, "opened %s: %zu node%s of unknown type kept as placeholders (saved unchanged)", path,
                      missing, missing == 1 ? "" : "s");
    else if (d.count) say_diags(app, "opened with warnings", &d);
    else fe_app_status(app, 4, "opened %s", path);
    fg_diags_free(&d);
    fe_files_offer_recovery(app);
    return 0;
}

void fe_files_new_doc(fe_app *app) {
    fg_diags_clear(&app->open_errors);
    replace_doc(app, fe_doc_new(app->reg));
    fe_app_status(app, 3, "new graph");
}

int fe_files_save_as(fe_app *app, const char *path) {
    fg_diags d = {0};
    fe_view v = {app->view.origin.x, app->view.origin.y, app->view.zoom / app->scale};
    fe_doc_set_view(app->doc, &v);
    int rc = fe_doc_save(app->doc, path, &d);
    if (rc == 0) {
        fe_app_status(app, 4, "saved %s", fe_doc_path(app->doc));
        recent_add(app->files, fe_doc_path(app->doc));
    } else {
        say_diags(app, "cannot save", &d);
    }
    fg_diags_free(&d);
    fe_files_update_title(app);
    return rc;
}

int fe_files_save(fe_app *app) {
    if (!fe_doc_path(app->doc)) {
        fe_files_prompt_save_as(app);
        return 1;
    }
    return fe_files_save_as(app, NULL);
}

/* ---- questions ------------------------------------------------------ */

static void act(fe_app *app, enum fe_files_action action, const char *path) {
    switch (action) {
    case FE_ACT_QUIT:
        fe_recovery_quit(app->recovery, app->doc);
        app->done = 1;
        break;
    case FE_ACT_OPEN: fe_files_open(app, path, 0); break;
    case FE_ACT_NEW: fe_files_new_doc(app); break;
    case FE_ACT_REVERT:
        if (fe_doc_path(app->doc)) {
            char *p = fg_strdup(fe_doc_path(app->doc));
            fe_recovery_remove(p);
            fe_files_open(app, p, 0);
            free(p);
        }
        break;
    default: break;
    }
}

void fe_files_request(fe_app *app, enum fe_files_action action, const char *path) {
    struct fe_files *f = app->files;
    if (action == FE_ACT_REVERT && !fe_doc_path(app->doc)) {
        fe_app_status(app, 4, "nothing to revert to: the graph was never saved");
        return;
    }
    if (!fe_doc_modified(app->doc)) {
        act(app, action, path);
        return;
    }
    free(f->pending_path);
    f->pending_path = path ? fg_strdup(path) : NULL;
    f->pending = action;
}

int fe_files_modal_open(const fe_app *app) { return app->files->pending != FE_ACT_NONE; }

void fe_files_offer_recovery(fe_app *app) {
    struct fe_files *f = app->files;
    char *found = fe_recovery_find(fe_doc_path(app->doc));
    if (!found) return;
    free(f->recovery_path);
    f->recovery_path = found;
    f->pending = FE_ACT_RESTORE;
}

static void restore(fe_app *app) {
    struct fe_files *f = app->files;
    fg_diags d = {0};
    if (fe_recovery_restore(app->doc, f->recovery_path, &d) == 0) {
        fe_history_clear(app->history);
        fe_selection_prune(app->selection, app->doc);
        fe_canvas_reset(app);
        fe_app_status(app, 6, "restored the unsaved changes from %s", f->recovery_path);
    } else {
        say_diags(app, "cannot restore", &d);
    }
    fg_diags_free(&d);
    fe_files_update_title(app);
}

/* D answers "Discard" (the buttons answer clicks, Enter and Escape). */
static int discard_key(fe_app *app) {
    int pressed = app->files->discard_pressed;
    app->files->discard_pressed = 0;
    return pressed;
}

void fe_files_modal_key(fe_app *app, const SDL_Event *e) {
    if (app->files->pending != FE_ACT_NONE && e->type == SDL_KEYDOWN && e->key.keysym.sym == SDLK_d)
        app->files->discard_pressed = 1;
}

void fe_files_modal(fe_app *app) {
    struct fe_files *f = app->files;
    if (f->pending == FE_ACT_NONE) return;
    char message[1400];
    int answer;
    if (f->pending == FE_ACT_RESTORE) {
        static const char *const buttons[] = {"Restore", "Discard (D)"};
        snprintf(message, sizeof message,
                 "The last session did not quit cleanly. Its unsaved changes were kept in\n%s\nRestore them?",
                 f->recovery_path);
        answer = fe_ui_modal(app->ui, "Restore unsaved changes?", message, buttons, 2);
        if (discard_key(app)) answer = 1;
        if (answer < 0) return;
        f->pending = FE_ACT_NONE;
        if (answer == 0) restore(app);
        else fe_recovery_remove(fe_doc_path(app->doc));
        return;
    }
    static const char *const buttons[] = {"Save", "Discard (D)", "Cancel"};
    const char *path = fe_doc_path(app->doc);
    snprintf(message, sizeof message, "%s has unsaved changes. Save them first?", path ? path : "The untitled graph");
    answer = fe_ui_modal(app->ui, "Unsaved changes", message, buttons, 3);
    if (discard_key(app)) answer = 1;
    if (answer < 0) return;
    enum fe_files_action action = f->pending;
    f->pending = FE_ACT_NONE;
    if (answer == 2) return;
    if (answer == 0 && fe_files_save(app) != 0) return; /* failed, or asks for a path first */
    act(app, action, f->pending_path);
}

/* ---- the path prompt ------------------------------------------------ */

static int starts_with(const char *s, const char *prefix, size_t n) { return strncmp(s, prefix, n) == 0; }

char *fe_path_complete(const char *typed) {
    const char *slash = strrchr(typed, '/');
    size_t dir_len = slash ? (size_t)(slash - typed) + 1 : 0;
    const char *base = typed + dir_len;
    size_t base_len = strlen(base);
    char *dir = dir_len ? strndup(typed, dir_len) : fg_strdup(".");
    DIR *dp = dir ? opendir(dir) : NULL;
    char *common = NULL;
    int count = 0, common_is_dir = 0;
    struct dirent *e;
    while (dp && (e = readdir(dp))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        if (e->d_name[0] == '.' && base[0] != '.') continue;
        if (!starts_with(e->d_name, base, base_len)) continue;
        count++;
        if (!common) {
            common = fg_strdup(e->d_name);
            char *full = fg_strfmt("%s/%s", dir, e->d_name);
            struct stat st;
            common_is_dir = full && stat(full, &st) == 0 && S_ISDIR(st.st_mode);
            free(full);
        } else {
            size_t i = 0;
            while (common[i] && common[i] == e->d_name[i]) i++;
            common[i] = 0;
        }
    }
    if (dp) closedir(dp);
    char *out = common ? fg_strfmt("%.*s%s%s", (int)dir_len, typed, common, count == 1 && common_is_dir ? "/" : "")
                       : fg_strdup(typed);
    free(common);
    free(dir);
    return out;
}

static void prompt(fe_app *app, enum prompt_kind kind) {
    struct fe_files *f = app->files;
    f->prompt = kind;
    f->recent_chosen = -1;
    const char *path = fe_doc_path(app->doc);
    snprintf(f->typed, sizeof f->typed, "%s", kind == PROMPT_SAVE_AS && path ? path : "");
    if (!f->typed[0] && getcwd(f->typed, sizeof f->typed - 1)) strcat(f->typed, "/");
}

void fe_files_prompt_open(fe_app *app) { prompt(app, PROMPT_OPEN); }
void fe_files_prompt_save_as(fe_app *app) { prompt(app, PROMPT_SAVE_AS); }
int fe_files_prompt_is_open(const fe_app *app) { return app->files->prompt != PROMPT_NONE; }

static void prompt_submit(fe_app *app) {
    struct fe_files *f = app->files;
    enum prompt_kind kind = f->prompt;
    char path[sizeof f->typed];
    snprintf(path, sizeof path, "%s", f->typed);
    f->prompt = PROMPT_NONE;
    if (!path[0]) return;
    if (kind == PROMPT_OPEN) fe_files_request(app, FE_ACT_OPEN, path);
    else fe_files_save_as(app, path);
}

static fe_rect prompt_rect(const fe_app *app) {
    float s = app->scale, w = 640 * s;
    size_t rows = app->files->prompt == PROMPT_OPEN ? app->files->recent_count : 0;
    float h = (56 + 22 * (float)rows + (rows ? 22 : 0)) * s;
    if (w > (float)app->width - 20 * s) w = (float)app->width - 20 * s;
    return fe_rect_make(((float)app->width - w) / 2, 80 * s, w, h);
}

int fe_files_event(fe_app *app, const SDL_Event *e) {
    struct fe_files *f = app->files;
    if (f->prompt == PROMPT_NONE) return 0;
    size_t len = strlen(f->typed);
    switch (e->type) {
    case SDL_TEXTINPUT:
        if (len + strlen(e->text.text) < sizeof f->typed) strcat(f->typed, e->text.text);
        return 1;
    case SDL_KEYDOWN:
        switch (e->key.keysym.sym) {
        case SDLK_ESCAPE: f->prompt = PROMPT_NONE; break;
        case SDLK_u:
            if (e->key.keysym.mod & KMOD_CTRL) f->typed[0] = 0; /* as in a shell */
            break;
        case SDLK_RETURN:
        case SDLK_KP_ENTER: prompt_submit(app); break;
        case SDLK_TAB: {
            char *c = fe_path_complete(f->typed);
            if (c) snprintf(f->typed, sizeof f->typed, "%s", c);
            free(c);
            break;
        }
        case SDLK_BACKSPACE:
            while (len > 0 && ((unsigned char)f->typed[len - 1] & 0xC0) == 0x80) len--;
            if (len > 0) f->typed[len - 1] = 0;
            else f->typed[0] = 0;
            break;
        case SDLK_UP:
        case SDLK_DOWN:
            if (f->prompt == PROMPT_OPEN && f->recent_count) {
                int n = (int)f->recent_count, c = f->recent_chosen + (e->key.keysym.sym == SDLK_DOWN ? 1 : -1);
                f->recent_chosen = c < 0 ? 0 : c >= n ? n - 1 : c;
                snprintf(f->typed, sizeof f->typed, "%s", f->recent[f->recent_chosen]);
            }
            break;
        default: break;
        }
        return 1;
    case SDL_MOUSEBUTTONDOWN: {
        fe_rect r = prompt_rect(app);
        float x = (float)e->button.x * app->scale, y = (float)e->button.y * app->scale;
        if (!fe_rect_contains(r, x, y)) {
            f->prompt = PROMPT_NONE;
            return 1;
        }
        long row = (long)((y - r.y - 56 * app->scale) / (22 * app->scale)) - 1;
        if (f->prompt == PROMPT_OPEN && y > r.y + 56 * app->scale && row >= 0 && (size_t)row < f->recent_count) {
            snprintf(f->typed, sizeof f->typed, "%s", f->recent[row]);
            prompt_submit(app);
        }
        return 1;
    }
    case SDL_MOUSEBUTTONUP:
    case SDL_MOUSEMOTION:
    case SDL_MOUSEWHEEL: return 1;
    default: return 0;
    }
}

void fe_files_draw(fe_app *app) {
    struct fe_files *f = app->files;
    if (f->prompt == PROMPT_NONE) return;
    fe_rect r = prompt_rect(app);
    float s = app->scale;
    int px = fe_ui_font_px(app->ui);
    fe_draw_rounded_rect(app->ui, r, 6 * s, fe_rgba(28, 30, 36, 250));
    fe_draw_rounded_rect_outline(app->ui, r, 6 * s, 1, fe_rgba(90, 110, 160, 255));
    fe_draw_text(app->ui, r.x + 10 * s, r.y + 6 * s, px,
                 f->prompt == PROMPT_OPEN ? "Open graph (Tab completes, Ctrl+U clears, Enter opens, Esc cancels)"
                                          : "Save as (Tab completes, Ctrl+U clears, Enter saves, Esc cancels)",
                 fe_rgba(170, 174, 182, 255));
    fe_rect field = fe_rect_make(r.x + 8 * s, r.y + 26 * s, r.w - 16 * s, 24 * s);
    fe_draw_rounded_rect(app->ui, field, 3 * s, fe_rgba(18, 19, 23, 255));
    fe_draw_push_clip(app->ui, field);
    float tw = fe_text_width(app->ui, px, f->typed), room = field.w - 16 * s;
    float tx = field.x + 6 * s - (tw > room ? tw - room : 0),
          ty = field.y + (field.h - fe_text_height(app->ui, px)) / 2;
    fe_draw_text(app->ui, tx, ty, px, f->typed, fe_rgba(240, 240, 245, 255));
    fe_draw_rect(app->ui, fe_rect_make(tx + tw + 1, ty, 2 * s, fe_text_height(app->ui, px)),
                 fe_rgba(240, 240, 245, 255));
    fe_draw_pop_clip(app->ui);
    if (f->prompt != PROMPT_OPEN || !f->recent_count) return;
    fe_draw_text(app->ui, r.x + 10 * s, r.y + 56 * s, px, "Recent files", fe_rgba(170, 174, 182, 255));
    for (size_t i = 0; i < f->recent_count; i++) {
        float y = r.y + (56 + 22 * (float)(i + 1)) * s;
        if ((int)i == f->recent_chosen)
            fe_draw_rect(app->ui, fe_rect_make(r.x + 4 * s, y, r.w - 8 * s, 22 * s), fe_rgba(60, 80, 130, 255));
        fe_draw_text(app->ui, r.x + 18 * s, y + 2 * s, px, f->recent[i], fe_rgba(220, 222, 228, 255));
    }
}
