/* imageio_oiio.cpp - the OpenImageIO bridge: PNG, JPEG, TIFF, EXR, HDR and
 * the rest, behind the small C interface of imageio_internal.h. Built only
 * with OpenImageIO (WITH_OIIO=1), as a module of its own
 * (libuvtrace-oiio.so.VERSION) that libuvtrace loads on first use
 * (oiio_module.c): its one exported symbol is uvt__oiio_module_v1, and it
 * calls nothing of libuvtrace (images are allocated with calloc, which
 * uvt_image_free pairs with).
 *
 * Nothing here prints and no exception leaves: every entry point catches
 * everything and returns a status with OIIO's own words in msg. OIIO keeps
 * per-object and per-thread error strings; they are always retrieved (and
 * so cleared) so that none is left pending. One leak we cannot plug from
 * outside: OpenImageIO 2.4's PNG reader keeps libpng's default error
 * printer, so a corrupt PNG also shows "libpng error: ..." on stderr (the
 * same text still arrives in msg).
 */
#include <cstddef>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "imageio_internal.h"

namespace {

void set_msg(char *msg, size_t size, const std::string &text)
{
    if (!msg || size == 0) return;
    std::string t = text;
    while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
    for (char &c : t)
        if (c == '\n') c = ' ';
    std::snprintf(msg, size, "%s", t.c_str());
}

/* OIIO's text, or `fallback` when it has none. */
std::string or_default(const std::string &text, const char *fallback)
{
    return text.empty() ? std::string(fallback) : text;
}

/* What uvt_image_new does, without calling into libuvtrace. */
bool new_image(uvt_image *img, int w, int h, int c)
{
    img->data = static_cast<float *>(std::calloc((size_t)w * (size_t)h * (size_t)c, sizeof(float)));
    if (!img->data) return false;
    img->width = w;
    img->height = h;
    img->channels = c;
    return true;
}

void free_image(uvt_image *img)
{
    std::free(img->data);
    img->data = nullptr;
    img->width = img->height = img->channels = 0;
}

uvt_status oiio_read(const char *path, uvt_image *img, int *int_bits,
                                     char *msg, size_t msgsize)
{
    img->width = img->height = img->channels = 0;
    img->data = nullptr;
    *int_bits = 0;
    try {
        /* uvt_image keeps straight alpha: ask readers (PNG, TIFF) not to
         * premultiply it. */
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(path, &config);
        if (!in) {
            set_msg(msg, msgsize,
                    "OpenImageIO cannot read it: " +
                        or_default(OIIO::geterror(), "no reader for this file"));
            return UVT_ERR_FORMAT;
        }
        const OIIO::ImageSpec spec = in->spec();
        if (spec.deep || spec.depth > 1) {
            in->close();
            (void)in->geterror();
            set_msg(msg, msgsize, "deep and volume images are not supported");
            return UVT_ERR_UNSUPPORTED;
        }
        if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1) {
            in->close();
            (void)in->geterror();
            set_msg(msg, msgsize, "the file has no pixels");
            return UVT_ERR_FORMAT;
        }
        const int keep = spec.nchannels < 4 ? spec.nchannels : 4;
        if (spec.width > UVT_IMAGE_MAX_DIM || spec.height > UVT_IMAGE_MAX_DIM ||
            (unsigned long long)spec.width * (unsigned long long)spec.height * (unsigned)keep >
                (unsigned long long)UVT_IMAGE_MAX_TEXELS) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "%d x %d x %d values exceed the limits (%d per side, %ld in all)",
                          spec.width, spec.height, keep, UVT_IMAGE_MAX_DIM,
                          (long)UVT_IMAGE_MAX_TEXELS);
            in->close();
            (void)in->geterror();
            set_msg(msg, msgsize, buf);
            return UVT_ERR_LIMIT;
        }
        const OIIO::TypeDesc::BASETYPE b = (OIIO::TypeDesc::BASETYPE)spec.format.basetype;
        if (!(b == OIIO::TypeDesc::HALF || b == OIIO::TypeDesc::FLOAT ||
              b == OIIO::TypeDesc::DOUBLE))
            *int_bits = (int)spec.format.size() * 8;
        if (!new_image(img, spec.width, spec.height, keep)) {
            in->close();
            (void)in->geterror();
            set_msg(msg, msgsize, "out of memory");
            return UVT_ERR_NOMEM;
        }
        if (!in->read_image(0, 0, 0, keep, OIIO::TypeDesc::FLOAT, img->data)) {
            set_msg(msg, msgsize,
                    "OpenImageIO failed to read the pixels: " +
                        or_default(in->geterror(), "unknown error"));
            in->close();
            (void)in->geterror();
            free_image(img);
            return UVT_ERR_FORMAT;
        }
        /* Some decoders finish "successfully" on damaged data and only
         * leave a message: libjpeg fills the rest of a truncated JPEG with
         * grey and says "Premature end of JPEG file". Any such message is a
         * failure: no partly grey texture. */
        const std::string late = in->geterror();
        in->close();
        (void)in->geterror();
        if (!late.empty()) {
            set_msg(msg, msgsize, "the decoder reports damaged or missing data: " + late);
            free_image(img);
            return UVT_ERR_FORMAT;
        }
        return UVT_OK;
    } catch (const std::bad_alloc &) {
        free_image(img);
        set_msg(msg, msgsize, "out of memory");
        return UVT_ERR_NOMEM;
    } catch (const std::exception &ex) {
        free_image(img);
        set_msg(msg, msgsize, std::string("OpenImageIO failed: ") + ex.what());
        return UVT_ERR_FORMAT;
    } catch (...) {
        free_image(img);
        set_msg(msg, msgsize, "OpenImageIO failed with an unknown exception");
        return UVT_ERR_FORMAT;
    }
}

uvt_status oiio_write(const char *path, int width, int height, int channels,
                                      const void *pixels, int is_uint8, char *msg,
                                      size_t msgsize)
{
    try {
        auto out = OIIO::ImageOutput::create(path);
        if (!out) {
            set_msg(msg, msgsize,
                    "OpenImageIO cannot write this format: " +
                        or_default(OIIO::geterror(), "no writer for the extension"));
            return UVT_ERR_UNSUPPORTED;
        }
        const std::string fmt = out->format_name();
        /* libjpeg calls exit() on an image above its JPEG_MAX_DIMENSION
         * (65500) instead of returning an error: refuse it here first. */
        if (fmt == "jpeg" && (width > 65500 || height > 65500)) {
            set_msg(msg, msgsize, "JPEG images are at most 65500 pixels wide and high");
            return UVT_ERR_LIMIT;
        }
        const OIIO::TypeDesc type = is_uint8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
        const size_t elem = is_uint8 ? 1 : sizeof(float);
        /* Channel mapping: gray becomes RGB where a format has no gray
         * (HDR, GIF, WebP), alpha (the last of 2 or 4) is dropped where it
         * has no alpha (JPEG, HDR). */
        const bool has_alpha = channels == 2 || channels == 4;
        const int colour = has_alpha ? channels - 1 : channels;
        const bool rgb_only = fmt == "hdr" || fmt == "gif" || fmt == "webp";
        const int colour_out = (rgb_only && colour == 1) ? 3 : colour;
        const bool alpha_out = has_alpha && out->supports("alpha") && fmt != "hdr";
        const int nch = colour_out + (alpha_out ? 1 : 0);
        const unsigned char *src = static_cast<const unsigned char *>(pixels);
        std::vector<unsigned char> mapped;
        if (nch != channels) {
            const size_t n = (size_t)width * (size_t)height;
            mapped.resize(n * (size_t)nch * elem);
            for (size_t i = 0; i < n; i++) {
                const unsigned char *t = src + i * (size_t)channels * elem;
                unsigned char *d = mapped.data() + i * (size_t)nch * elem;
                for (int c = 0; c < colour_out; c++)
                    std::memcpy(d + (size_t)c * elem, t + (size_t)(colour == 1 ? 0 : c) * elem,
                                elem);
                if (alpha_out)
                    std::memcpy(d + (size_t)colour_out * elem,
                                t + (size_t)(channels - 1) * elem, elem);
            }
            src = mapped.data();
        }
        OIIO::ImageSpec spec(width, height, nch, type);
        if (nch == 1) {
            spec.channelnames.assign(1, "Y");
        } else if (nch == 2) {
            spec.channelnames.clear();
            spec.channelnames.push_back("Y");
            spec.channelnames.push_back("A");
            spec.alpha_channel = 1;
        } else if (nch == 4) {
            spec.alpha_channel = 3;
        }
        spec.attribute("oiio:UnassociatedAlpha", 1);
        spec.attribute("oiio:ColorSpace", is_uint8 ? "sRGB" : "Linear");
        if (!out->open(path, spec)) {
            set_msg(msg, msgsize,
                    "OpenImageIO cannot create the file: " +
                        or_default(out->geterror(), "unknown error"));
            return UVT_ERR_IO;
        }
        if (!out->write_image(type, src)) {
            set_msg(msg, msgsize,
                    "OpenImageIO failed to write the pixels: " +
                        or_default(out->geterror(), "unknown error"));
            out->close();
            (void)out->geterror();
            return UVT_ERR_IO;
        }
        if (!out->close()) {
            set_msg(msg, msgsize,
                    "OpenImageIO failed to finish the file: " +
                        or_default(out->geterror(), "unknown error"));
            return UVT_ERR_IO;
        }
        (void)out->geterror();
        return UVT_OK;
    } catch (const std::bad_alloc &) {
        set_msg(msg, msgsize, "out of memory");
        return UVT_ERR_NOMEM;
    } catch (const std::exception &ex) {
        set_msg(msg, msgsize, std::string("OpenImageIO failed: ") + ex.what());
        return UVT_ERR_IO;
    } catch (...) {
        set_msg(msg, msgsize, "OpenImageIO failed with an unknown exception");
        return UVT_ERR_IO;
    }
}

int oiio_knows_extension(const char *ext)
{
    try {
        /* "extension_list" reads "tiff:tif,tiff,tx;png:png;...": one
         * format name, a colon, its extensions, formats split by ';'. */
        std::string list;
        if (!OIIO::getattribute("extension_list", list)) return 0;
        const std::string want(ext);
        /* "term" would print the image on the terminal, "null" writes
         * nothing: neither is an image file. */
        if (want == "term" || want == "null" || want == "nul") return 0;
        size_t pos = 0;
        while (pos < list.size()) {
            size_t end = list.find(';', pos);
            if (end == std::string::npos) end = list.size();
            size_t colon = list.find(':', pos);
            if (colon != std::string::npos && colon < end) {
                size_t p = colon + 1;
                while (p < end) {
                    size_t comma = list.find(',', p);
                    if (comma == std::string::npos || comma > end) comma = end;
                    if (list.compare(p, comma - p, want) == 0 && comma - p == want.size())
                        return 1;
                    p = comma + 1;
                }
            }
            pos = end + 1;
        }
        return 0;
    } catch (...) {
        return 0;
    }
}

} // namespace

/* The module's only export (imageio_internal.h). */
extern "C" {
extern __attribute__((visibility("default"))) const uvt__oiio_module uvt__oiio_module_v1;
const uvt__oiio_module uvt__oiio_module_v1 = {UVT__OIIO_ABI, oiio_read, oiio_write,
                                              oiio_knows_extension,
                                              "OpenImageIO " OIIO_VERSION_STRING};
}
