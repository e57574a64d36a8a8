// The registry of display image writers: one line each (display_writer.h).

#include "display_writer.h"

namespace penumbra::color {

const DisplayImageWriter& png_writer();   // formats/png.cpp
const DisplayImageWriter& tiff_writer();  // formats/tiff.cpp
const DisplayImageWriter& jpeg_writer();  // formats/jpeg.cpp
const DisplayImageWriter& hdr_writer();   // formats/hdr.cpp

const std::vector<const DisplayImageWriter*>& display_image_writers() {
  static const std::vector<const DisplayImageWriter*> all = {&png_writer(), &tiff_writer(),
                                                             &jpeg_writer(), &hdr_writer()};
  return all;
}

}  // namespace penumbra::color
