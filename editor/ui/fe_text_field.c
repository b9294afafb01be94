#include "fe_text_field.h"

#include <stdlib.h>
#include <string.h>

#include "fe_utf8.h"

static char *fallback_clipboard;
static bool last_copy_was_sdl;

static void release_fallback_clipboard(void) {
    free(fallback_clipboard);
    fallback_clipboard = NULL;
}

void fe_text_clamp(fe_text_edit *st, const char *buf) {
    size_t len = strlen(buf);
    if (st->caret > len) st->caret = len;
    if (st->anchor > len) st->anchor = len;
    /* Snap to a boundary if an offset landed inside a sequence. */
    if (st->caret < len && fe_utf8_prev_boundary(buf, fe_utf8_next_boundary(buf, len, st->caret)) != st->caret)
        st->caret = fe_utf8_prev_boundary(buf, st->caret);
    if (st->anchor < len && fe_utf8_prev_boundary(buf, fe_utf8_next_boundary(buf, len, st->anchor)) != st->anchor)
        st->anchor = fe_utf8_prev_boundary(buf, st->anchor);
}

bool fe_text_has_selection(const fe_text_edit *st) { return st->caret != st->anchor; }

void fe_text_selection(const fe_text_edit *st, size_t *start, size_t *end) {
    *start = st->caret < st->anchor ? st->caret : st->anchor;
    *end = st->caret < st->anchor ? st->anchor : st->caret;
}

void fe_text_select_all(fe_text_edit *st, const char *buf) {
    st->anchor = 0;
    st->caret = strlen(buf);
}

bool fe_text_delete_selection(fe_text_edit *st, char *buf) {
    size_t start, end;
    fe_text_selection(st, &start, &end);
    if (start == end) return false;
    memmove(buf + start, buf + end, strlen(buf + end) + 1);
    st->caret = st->anchor = start;
    return true;
}

bool fe_text_insert(fe_text_edit *st, char *buf, size_t cap, const char *s) {
    if (cap == 0) return false;
    bool changed = fe_text_delete_selection(st, buf);
    size_t len = strlen(buf), add = strlen(s);
    size_t room = cap - 1 - len;
    size_t fit = fe_utf8_fit(s, add, room);
    if (fit == 0) return changed;
    memmove(buf + st->caret + fit, buf + st->caret, len - st->caret + 1);
    memcpy(buf + st->caret, s, fit);
    for (size_t i = st->caret; i < st->caret + fit; i++)
        if (buf[i] == '\n' || buf[i] == '\r' || buf[i] == '\t') buf[i] = ' ';
    st->caret += fit;
    st->anchor = st->caret;
    return true;
}

/* Word characters: letters and digits, any non-ASCII code point, '_'. */
static bool is_word_byte(char c) {
    unsigned char u = (unsigned char)c;
    return u >= 0x80 || u == '_' || (u >= '0' && u <= '9') || ((u | 0x20) >= 'a' && (u | 0x20) <= 'z');
}

static size_t word_left(const char *buf, size_t i) {
    while (i > 0 && !is_word_byte(buf[i - 1])) i = fe_utf8_prev_boundary(buf, i);
    while (i > 0 && is_word_byte(buf[i - 1])) i = fe_utf8_prev_boundary(buf, i);
    return i;
}

static size_t word_right(const char *buf, size_t i) {
    size_t len = strlen(buf);
    while (i < len && is_word_byte(buf[i])) i = fe_utf8_next_boundary(buf, len, i);
    while (i < len && !is_word_byte(buf[i])) i = fe_utf8_next_boundary(buf, len, i);
    return i;
}

static void delete_range(fe_text_edit *st, char *buf, size_t start, size_t end) {
    memmove(buf + start, buf + end, strlen(buf + end) + 1);
    st->caret = st->anchor = start;
}

bool fe_text_backspace(fe_text_edit *st, char *buf, bool word) {
    if (fe_text_delete_selection(st, buf)) return true;
    if (st->caret == 0) return false;
    size_t start = word ? word_left(buf, st->caret) : fe_utf8_prev_boundary(buf, st->caret);
    delete_range(st, buf, start, st->caret);
    return true;
}

bool fe_text_delete(fe_text_edit *st, char *buf, bool word) {
    if (fe_text_delete_selection(st, buf)) return true;
    size_t len = strlen(buf);
    if (st->caret >= len) return false;
    size_t end = word ? word_right(buf, st->caret) : fe_utf8_next_boundary(buf, len, st->caret);
    delete_range(st, buf, st->caret, end);
    return true;
}

static void move_to(fe_text_edit *st, size_t to, bool extend) {
    st->caret = to;
    if (!extend) st->anchor = to;
}

void fe_text_left(fe_text_edit *st, const char *buf, bool word, bool extend) {
    size_t start, end;
    fe_text_selection(st, &start, &end);
    if (!extend && start != end && !word) {
        move_to(st, start, false);
        return;
    }
    move_to(st, word ? word_left(buf, st->caret) : fe_utf8_prev_boundary(buf, st->caret), extend);
}

void fe_text_right(fe_text_edit *st, const char *buf, bool word, bool extend) {
    size_t start, end;
    fe_text_selection(st, &start, &end);
    if (!extend && start != end && !word) {
        move_to(st, end, false);
        return;
    }
    size_t len = strlen(buf);
    move_to(st, word ? word_right(buf, st->caret) : fe_utf8_next_boundary(buf, len, st->caret), extend);
}

void fe_text_home(fe_text_edit *st, bool extend) { move_to(st, 0, extend); }

void fe_text_end(fe_text_edit *st, const char *buf, bool extend) { move_to(st, strlen(buf), extend); }

bool fe_text_copy(const fe_text_edit *st, const char *buf) {
    size_t start, end;
    fe_text_selection(st, &start, &end);
    if (start == end) return false;
    char *text = malloc(end - start + 1);
    if (!text) return false;
    memcpy(text, buf + start, end - start);
    text[end - start] = '\0';
    last_copy_was_sdl = SDL_SetClipboardText(text) == 0;
    if (!fallback_clipboard) atexit(release_fallback_clipboard);
    free(fallback_clipboard);
    fallback_clipboard = text;
    return true;
}

bool fe_text_cut(fe_text_edit *st, char *buf) { return fe_text_copy(st, buf) && fe_text_delete_selection(st, buf); }

bool fe_text_paste(fe_text_edit *st, char *buf, size_t cap) {
    bool changed = false;
    if (SDL_HasClipboardText()) {
        char *text = SDL_GetClipboardText();
        if (text) {
            changed = fe_text_insert(st, buf, cap, text);
            SDL_free(text);
            return changed;
        }
    }
    if (fallback_clipboard && !last_copy_was_sdl) changed = fe_text_insert(st, buf, cap, fallback_clipboard);
    return changed;
}

bool fe_text_clipboard_is_sdl(void) { return last_copy_was_sdl; }

fe_text_key_result fe_text_key(fe_text_edit *st, char *buf, size_t cap, SDL_Keycode key, SDL_Keymod mods) {
    bool shift = (mods & KMOD_SHIFT) != 0;
    bool ctrl = (mods & (KMOD_CTRL | KMOD_GUI)) != 0;
    switch (key) {
    case SDLK_LEFT: fe_text_left(st, buf, ctrl, shift); return FE_TEXT_KEY_MOVED;
    case SDLK_RIGHT: fe_text_right(st, buf, ctrl, shift); return FE_TEXT_KEY_MOVED;
    case SDLK_HOME: fe_text_home(st, shift); return FE_TEXT_KEY_MOVED;
    case SDLK_END: fe_text_end(st, buf, shift); return FE_TEXT_KEY_MOVED;
    case SDLK_BACKSPACE: return fe_text_backspace(st, buf, ctrl) ? FE_TEXT_KEY_EDITED : FE_TEXT_KEY_MOVED;
    case SDLK_DELETE: return fe_text_delete(st, buf, ctrl) ? FE_TEXT_KEY_EDITED : FE_TEXT_KEY_MOVED;
    default: break;
    }
    if (!ctrl) return FE_TEXT_KEY_IGNORED;
    switch (key) {
    case SDLK_a: fe_text_select_all(st, buf); return FE_TEXT_KEY_MOVED;
    case SDLK_c: fe_text_copy(st, buf); return FE_TEXT_KEY_MOVED;
    case SDLK_x: return fe_text_cut(st, buf) ? FE_TEXT_KEY_EDITED : FE_TEXT_KEY_MOVED;
    case SDLK_v: return fe_text_paste(st, buf, cap) ? FE_TEXT_KEY_EDITED : FE_TEXT_KEY_MOVED;
    default: return FE_TEXT_KEY_IGNORED;
    }
}
