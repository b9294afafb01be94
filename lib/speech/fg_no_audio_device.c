/* A stand-in for libpcaudio.so.0 with no audio device (fg_espeak_lib.h
 * says why).  Built with the soname libpcaudio.so.0 and no libraries of
 * its own; these are the functions libespeak-ng 1.51 imports from it.
 * create_audio_device_object returning NULL is what the real library
 * does where it finds no device, and libespeak-ng then leaves audio
 * alone: samples reach its callback only. */
#include <stddef.h>
#include <stdint.h>

#define EXPORT __attribute__((visibility("default")))

struct audio_object;

EXPORT struct audio_object *create_audio_device_object(const char *device, const char *application_name,
                                                       const char *description) {
    (void)device, (void)application_name, (void)description;
    return NULL;
}

EXPORT int audio_object_open(struct audio_object *object, int format, uint32_t rate, uint8_t channels) {
    (void)object, (void)format, (void)rate, (void)channels;
    return -1;
}

EXPORT void audio_object_close(struct audio_object *object) { (void)object; }

EXPORT void audio_object_destroy(struct audio_object *object) { (void)object; }

EXPORT int audio_object_write(struct audio_object *object, const void *data, size_t bytes) {
    (void)object, (void)data, (void)bytes;
    return -1;
}

EXPORT int audio_object_drain(struct audio_object *object) {
    (void)object;
    return 0;
}

EXPORT int audio_object_flush(struct audio_object *object) {
    (void)object;
    return 0;
}

EXPORT const char *audio_object_strerror(struct audio_object *object, int error) {
    (void)object, (void)error;
    return "no audio device (facegraph's stand-in libpcaudio)";
}
