#pragma once
// Private to tactex::perception's OpenCV users (GrabCut, the colour border): the structuring element
// of a square (chessboard) erosion or dilation.

#include <opencv2/imgproc.hpp>

namespace tactex::perception::detail {

/// The (2 radius + 1)-pixel square: erodes or dilates by `radius` pixels in chessboard distance.
inline cv::Mat squareKernel(int radius) {
  return cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1));
}

}  // namespace tactex::perception::detail
