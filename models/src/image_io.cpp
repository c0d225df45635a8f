#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace tactex {

std::string temporarySibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  return (dir / ("." + p.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                 std::to_string(counter++)))
      .string();
}

void atomicRename(const std::string& from, const std::string& path) {
  std::error_code ec;
  fs::rename(from, path, ec);
  if (ec) throw InputError(path, "cannot move finished output into place: " + ec.message());
}

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write, bool binary) {
  const std::string tmp = temporarySibling(path);
  {
    std::ofstream out(tmp, binary ? std::ios::binary : std::ios::openmode{});
    if (!out) throw InputError(path, "cannot open for writing");
    write(out);
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path, "write failed");
    }
  }
  atomicRename(tmp, path);
}

void writeFolderAtomically(const std::string& target, const std::string& marker, const std::string& what,
                           const std::function<void(const std::string& staging)>& write) {
  const std::string staging = temporarySibling(target);
  fs::create_directories(staging);
  try {
    write(staging);
    publishFolder(staging, target, marker, what);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    throw;
  }
}

void publishFolder(const std::string& staging, const std::string& target_path, const std::string& marker,
                   const std::string& what) {
  const fs::path target(target_path);
  std::error_code ec;
  std::string aside;
  if (fs::exists(fs::symlink_status(target, ec))) {
    if (!fs::is_directory(fs::symlink_status(target, ec)))
      throw InputError(target_path, "exists and is not a folder; refusing to replace it with a " + what);
    if (fs::is_empty(target, ec)) {
      fs::remove(target, ec);
    } else if (fs::is_regular_file(target / marker, ec)) {
      aside = temporarySibling(target_path);
      fs::rename(target, aside, ec);
      if (ec) throw InputError(target_path, "cannot move the earlier output aside: " + ec.message());
    } else {
      throw InputError(target_path, "folder exists, has files and is not a " + what + " (no " + marker +
                                        "); refusing to replace it");
    }
  }
  try {
    atomicRename(staging, target_path);
  } catch (...) {
    if (!aside.empty()) fs::rename(aside, target, ec);  // put the earlier output back
    throw;
  }
  if (!aside.empty()) fs::remove_all(aside, ec);
}

namespace {

void writeMat(const cv::Mat& mat, const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) throw InputError(path, "folder does not exist");
  const std::string tmp = temporarySibling(path) + ".png";
  bool ok = false;
  try {
    ok = cv::imwrite(tmp, mat);
  } catch (const cv::Exception& e) {
    ok = false;
  }
  if (!ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError(path, "cannot write PNG");
  }
  atomicRename(tmp, path);
}

cv::Mat readMat(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "file not found");
  if (!fs::is_regular_file(path)) throw InputError(path, "not a regular file");
  cv::Mat mat;
  try {
    mat = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    mat.release();
  }
  if (mat.empty()) throw InputError(path, "not a readable image (corrupt or unknown format)");
  return mat;
}

}  // namespace

void writePng16(const Image<std::uint16_t>& image, const std::string& path) {
  cv::Mat mat(image.height, image.width, CV_16UC1, const_cast<std::uint16_t*>(image.data.data()));
  writeMat(mat, path);
}

void writePngRgb(const Image<Rgb8>& image, const std::string& path) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<Rgb8*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  writeMat(bgr, path);
}

void drawText(Image<Rgb8>& image, const std::string& text, int u, int v, Rgb8 color, double scale) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, image.data.data());  // shares the pixels
  const cv::Point at(u, v);
  cv::putText(rgb, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
  cv::putText(rgb, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(color.r, color.g, color.b), 1, cv::LINE_AA);
}

Image<std::uint16_t> readImage16(const std::string& path) {
  const cv::Mat mat = readMat(path);
  if (mat.depth() != CV_16U || mat.channels() != 1)
    throw InputError(path, "expected a 16-bit single-channel PNG, found " + std::to_string(mat.channels()) +
                               " channel(s) of " + (mat.depth() == CV_8U ? "8" : mat.depth() == CV_16U ? "16" : "other") +
                               "-bit samples");
  Image<std::uint16_t> image(mat.cols, mat.rows);
  for (int v = 0; v < mat.rows; ++v)
    std::memcpy(&image.data[image.index(0, v)], mat.ptr<std::uint16_t>(v), sizeof(std::uint16_t) * mat.cols);
  return image;
}

Image<Rgb8> readImageRgb(const std::string& path) {
  cv::Mat mat = readMat(path);
  if (mat.depth() != CV_8U || (mat.channels() != 3 && mat.channels() != 1 && mat.channels() != 4))
    throw InputError(path, "expected an 8-bit colour PNG, found " + std::to_string(mat.channels()) +
                               " channel(s) of " + (mat.depth() == CV_16U ? "16" : "other") + "-bit samples");
  cv::Mat rgb;
  if (mat.channels() == 1) cv::cvtColor(mat, rgb, cv::COLOR_GRAY2RGB);
  else if (mat.channels() == 4) cv::cvtColor(mat, rgb, cv::COLOR_BGRA2RGB);
  else cv::cvtColor(mat, rgb, cv::COLOR_BGR2RGB);
  Image<Rgb8> image(rgb.cols, rgb.rows);
  for (int v = 0; v < rgb.rows; ++v) std::memcpy(&image.data[image.index(0, v)], rgb.ptr<std::uint8_t>(v), 3u * rgb.cols);
  return image;
}

}  // namespace tactex
