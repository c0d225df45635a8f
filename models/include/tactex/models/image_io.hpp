#pragma once
// PNG reading and writing for the image types (OpenCV stays inside image_io.cpp).

#include <tactex/models/image.hpp>

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>

namespace tactex {

/// Each write goes to a temporary name in the same folder, then is renamed into place.
/// Throws InputError naming the file when the folder is missing or encoding fails.
void writePng16(const Image<std::uint16_t>& image, const std::string& path);
void writePngRgb(const Image<Rgb8>& image, const std::string& path);

/// Read any format OpenCV reads (PNG, TIFF, ...). Throw InputError "PATH: problem" when the file is
/// missing or not an image of that kind: a 16-bit single-channel image, an 8-bit 3-channel (or
/// 8-bit grey / 4-channel, converted) image respectively.
Image<std::uint16_t> readImage16(const std::string& path);
Image<Rgb8> readImageRgb(const std::string& path);

/// Writes `text` (a short label, e.g. a candidate id) with its lower-left corner at pixel (u, v),
/// in OpenCV's built-in Hershey font, on a dark outline so it reads on any background.
void drawText(Image<Rgb8>& image, const std::string& text, int u, int v, Rgb8 color = {255, 255, 255}, double scale = 0.6);

/// Renames a finished temporary file or folder onto `path` (atomic on one filesystem).
void atomicRename(const std::string& from, const std::string& path);
/// Moves a finished `staging` folder onto `target`. An earlier output there (a folder holding
/// `marker`, e.g. capture.yaml) is replaced, an empty folder too; anything else is refused with an
/// InputError, so user files are never deleted. Readers see the old or the new folder, never half.
/// `what` names such an output in messages ("capture").
void publishFolder(const std::string& staging, const std::string& target, const std::string& marker,
                   const std::string& what);

/// Writes a file through `write(stream)` into a temporary sibling, then renames it onto `path`;
/// throws InputError naming `path` (and removes the temporary) when it cannot be written.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                         bool binary = true);

/// Runs `write(staging_folder)` in a fresh folder beside `target`, then publishFolder()s it (same
/// `marker` and `what`); if `write` throws, the staging folder is removed and the exception goes on,
/// so nothing half-written is left.
void writeFolderAtomically(const std::string& target, const std::string& marker, const std::string& what,
                           const std::function<void(const std::string& staging)>& write);

/// "<dir>/.<name>.tmp-<pid>-<counter>" beside `path`.
std::string temporarySibling(const std::string& path);

}  // namespace tactex
