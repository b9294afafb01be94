#define _GNU_SOURCE
#include "ck_linkage.h"

#include <dlfcn.h>
#include <elf.h>
#include <fcntl.h>
#include <link.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#if __SIZEOF_POINTER__ == 8
#define CK_ELFCLASS ELFCLASS64
#define CK_ST_BIND ELF64_ST_BIND
#else
#define CK_ELFCLASS ELFCLASS32
#define CK_ST_BIND ELF32_ST_BIND
#endif

#define CK_NEEDED_MAX 64
#define CK_SHOWN_MAX 6

typedef struct elf_view {
    const unsigned char *data;
    size_t size;
    const ElfW(Sym) * syms;
    size_t sym_count;
    const char *strs; /* the dynamic string table */
    size_t strs_size;
    const ElfW(Dyn) * dyn;
    size_t dyn_count;
} elf_view;

static int in_file(const elf_view *v, size_t off, size_t bytes) { return off <= v->size && bytes <= v->size - off; }

/* Finds .dynsym, its string table and .dynamic; 0 or -1 (not an ELF
 * object of this machine's class). */
static int elf_open(elf_view *v) {
    const ElfW(Ehdr) *eh = (const void *)v->data;
    if (v->size < sizeof *eh || memcmp(eh->e_ident, ELFMAG, SELFMAG) != 0 || eh->e_ident[EI_CLASS] != CK_ELFCLASS ||
        eh->e_shentsize != sizeof(ElfW(Shdr)) || !in_file(v, eh->e_shoff, (size_t)eh->e_shnum * sizeof(ElfW(Shdr))))
        return -1;
    const ElfW(Shdr) *sh = (const void *)(v->data + eh->e_shoff);
    for (size_t i = 0; i < eh->e_shnum; i++) {
        if (!in_file(v, sh[i].sh_offset, sh[i].sh_size)) continue;
        if (sh[i].sh_type == SHT_DYNSYM && sh[i].sh_link < eh->e_shnum) {
            const ElfW(Shdr) *st = &sh[sh[i].sh_link];
            if (!in_file(v, st->sh_offset, st->sh_size)) continue;
            v->syms = (const void *)(v->data + sh[i].sh_offset);
            v->sym_count = sh[i].sh_size / sizeof(ElfW(Sym));
            v->strs = (const char *)(v->data + st->sh_offset);
            v->strs_size = st->sh_size;
        } else if (sh[i].sh_type == SHT_DYNAMIC) {
            v->dyn = (const void *)(v->data + sh[i].sh_offset);
            v->dyn_count = sh[i].sh_size / sizeof(ElfW(Dyn));
        }
    }
    return v->syms && v->strs ? 0 : -1;
}

static const char *elf_str(const elf_view *v, size_t off) {
    if (off >= v->strs_size || !memchr(v->strs + off, 0, v->strs_size - off)) return NULL;
    return v->strs + off;
}

/* The full path of the loaded object whose file name is soname. */
static const char *loaded_path(void *handle, const char *soname) {
    struct link_map *m = NULL;
    if (dlinfo(handle, RTLD_DI_LINKMAP, &m) != 0) return NULL;
    while (m && m->l_prev) m = m->l_prev;
    for (; m; m = m->l_next) {
        const char *base = strrchr(m->l_name, '/');
        if (strcmp(base ? base + 1 : m->l_name, soname) == 0) return m->l_name;
    }
    return NULL;
}

/* A sanitizer runtime: it supplies only its own symbols to instrumented
 * code, but brings libm and more along, which would hide under-linking. */
static int sanitizer_runtime(const char *soname) {
    return strncmp(soname, "libasan.", 8) == 0 || strncmp(soname, "libubsan.", 9) == 0 ||
           strncmp(soname, "liblsan.", 8) == 0 || strncmp(soname, "libtsan.", 8) == 0;
}

/* Symbols the sanitizers' runtime supplies to instrumented code. */
static int sanitizer_symbol(const char *s) {
    return strncmp(s, "__asan_", 7) == 0 || strncmp(s, "__ubsan_", 8) == 0 || strncmp(s, "__lsan_", 7) == 0 ||
           strncmp(s, "__sanitizer_", 12) == 0;
}

void ck_check_linkage(ck_report *r, const char *file, void *handle) {
    int fd = open(file, O_RDONLY | O_CLOEXEC);
    struct stat st;
    if (fd < 0 || fstat(fd, &st) != 0 || st.st_size <= 0) {
        if (fd >= 0) close(fd);
        WARN(r, file, "cannot read the file to check its linking");
        return;
    }
    elf_view v = {0};
    v.size = (size_t)st.st_size;
    v.data = mmap(NULL, v.size, PROT_READ, MAP_PRIVATE, fd, 0);
    close(fd);
    if (v.data == MAP_FAILED) {
        WARN(r, file, "cannot map the file to check its linking");
        return;
    }
    if (elf_open(&v) != 0) {
        WARN(r, file, "no dynamic symbol table found: linking not checked");
        munmap((void *)v.data, v.size);
        return;
    }
    /* The libraries it names, as loaded for it. */
    void *needed[CK_NEEDED_MAX];
    size_t nneeded = 0;
    char names[256] = "";
    for (size_t i = 0; i < v.dyn_count && v.dyn[i].d_tag != DT_NULL; i++) {
        if (v.dyn[i].d_tag != DT_NEEDED || nneeded == CK_NEEDED_MAX) continue;
        const char *so = elf_str(&v, v.dyn[i].d_un.d_val);
        if (so && sanitizer_runtime(so)) continue;
        const char *path = so ? loaded_path(handle, so) : NULL;
        void *h = path ? dlopen(path, RTLD_LAZY | RTLD_NOLOAD) : NULL;
        if (h) needed[nneeded++] = h;
        size_t used = strlen(names);
        if (so) snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "", so);
    }
    size_t undefined = 0, missing = 0;
    char shown[300] = "";
    for (size_t i = 1; i < v.sym_count; i++) {
        const ElfW(Sym) *s = &v.syms[i];
        if (s->st_shndx != SHN_UNDEF || CK_ST_BIND(s->st_info) == STB_WEAK) continue;
        const char *name = elf_str(&v, s->st_name);
        if (!name || !*name) continue;
        undefined++;
        int found = 0;
        for (size_t k = 0; k < nneeded && !found; k++) found = dlsym(needed[k], name) != NULL;
        if (found || sanitizer_symbol(name)) continue;
        if (missing++ < CK_SHOWN_MAX) {
            size_t used = strlen(shown);
            snprintf(shown + used, sizeof shown - used, "%s%s", used ? ", " : "", name);
        }
    }
    for (size_t k = 0; k < nneeded; k++) dlclose(needed[k]);
    munmap((void *)v.data, v.size);
    if (missing)
        FAIL(r, file,
             "under-linked: %zu undefined symbol(s) (%s%s) are defined by none of the libraries it links "
             "(%s): it loads only where the program happens to provide them; link their library (e.g. -lm for sin)",
             missing, shown, missing > CK_SHOWN_MAX ? ", ..." : "", names[0] ? names : "none");
    else
        PASS(r, file, "links what it uses: its %zu undefined symbol(s) resolve in the libraries it names (%s)",
             undefined, names[0] ? names : "none");
}
