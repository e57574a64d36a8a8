#pragma once
// The C interface of penumbra_oiio, the module that holds OpenImageIO. Debian's OpenImageIO
// pulls in some 240 shared libraries (OpenCV, FFmpeg, LibRaw, ...): linked into the program,
// they took every command's start from a few milliseconds to 0.54 s. So the display formats that
// need it load it on first use (display_image.cpp), and nothing else pays.

#include <cstddef>

extern "C" {

/// Pixel types of penumbra_oiio_encode.
enum { kOiioUint8 = 0, kOiioUint16 = 1, kOiioFloat = 2 };

/// Encodes interleaved pixels as the format `extension` names ("tif", "jpg", "hdr", "png") into
/// memory: *bytes (free with penumbra_oiio_free), *size. `keys`/`values`: `attributes` string
/// attributes. Returns 0, else writes a message to `error` (of `error_size` bytes).
int penumbra_oiio_encode(const char* extension, int width, int height, int channels, int type,
                         const void* pixels, const char* const* keys, const char* const* values,
                         int attributes, char** bytes, size_t* size, char* error,
                         size_t error_size);

/// Reads an image as floats: *pixels (free with penumbra_oiio_free). Returns 0, else writes a
/// message to `error`.
int penumbra_oiio_read(const char* path, int* width, int* height, int* channels, float** pixels,
                       char* error, size_t error_size);

void penumbra_oiio_free(void* memory);
}
