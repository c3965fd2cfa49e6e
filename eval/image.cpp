#include "eval/image.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.hpp"
#include "io/atomic.hpp"

namespace ogm::eval {

Image::Image(int w, int h, Rgb fill) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4) {
  for (std::size_t i = 0; i < rgba.size(); i += 4) {
    rgba[i] = fill[0];
    rgba[i + 1] = fill[1];
    rgba[i + 2] = fill[2];
    rgba[i + 3] = 255;
  }
}

namespace {
cv::Mat toBgr(const Image& img) {
  cv::Mat rgba(img.height, img.width, CV_8UC4, const_cast<std::uint8_t*>(img.rgba.data()));
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  return bgr;
}
}  // namespace

void writePng(const Image& img, const std::filesystem::path& file) {
  if (img.empty()) throw core::Error("eval::writePng: empty image for " + file.string());
  io::AtomicPath out(file);
  // a temporary name OpenCV recognises as PNG
  const auto tmp = out.tmp().string() + ".png";
  bool ok = false;
  try {
    ok = cv::imwrite(tmp, toBgr(img), {cv::IMWRITE_PNG_COMPRESSION, 6});
  } catch (const cv::Exception& e) {
    throw core::Error("eval::writePng: cannot write " + file.string() + ": " + e.what());
  }
  if (!ok) throw core::Error("eval::writePng: cannot write " + file.string());
  std::error_code ec;
  std::filesystem::rename(tmp, out.tmp(), ec);
  if (ec) throw core::Error("eval::writePng: cannot write " + file.string() + ": " + ec.message());
  out.commit();
}

Image readPng(const std::filesystem::path& file) {
  const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw core::Error("eval::readPng: cannot read image " + file.string());
  Image img(bgr.cols, bgr.rows);
  cv::Mat rgba(img.height, img.width, CV_8UC4, img.rgba.data());
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  return img;
}

void paste(Image& dst, const Image& src, int x, int y) {
  for (int r = 0; r < src.height; ++r) {
    const int dy = y + r;
    if (dy < 0 || dy >= dst.height) continue;
    const int x0 = std::max(0, -x), x1 = std::min(src.width, dst.width - x);
    if (x1 <= x0) continue;
    std::copy(src.at(x0, r), src.at(x0, r) + 4 * (x1 - x0), dst.at(x + x0, dy));
  }
}

void drawText(Image& img, const std::string& text, int x, int y, double scale, Rgb c) {
  cv::Mat m(img.height, img.width, CV_8UC4, img.rgba.data());
  cv::putText(m, text, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(c[0], c[1], c[2], 255), 1, cv::LINE_AA);
}

Image tileGrid(const std::vector<std::vector<Image>>& tiles, const std::vector<std::string>& row_labels,
               const std::vector<std::string>& col_labels, int gap, int left, int top, Rgb background, Rgb text) {
  std::size_t ncols = 0;
  for (const auto& row : tiles) ncols = std::max(ncols, row.size());
  std::vector<int> widths(ncols, 0), heights(tiles.size(), 0);
  for (std::size_t r = 0; r < tiles.size(); ++r)
    for (std::size_t c = 0; c < tiles[r].size(); ++c) {
      widths[c] = std::max(widths[c], tiles[r][c].width);
      heights[r] = std::max(heights[r], tiles[r][c].height);
    }
  int W = left + gap, H = top + gap;
  for (int w : widths) W += w + gap;
  for (int h : heights) H += h + gap;
  Image out(W, H, background);
  int y = top + gap;
  for (std::size_t r = 0; r < tiles.size(); ++r) {
    int x = left + gap;
    if (r < row_labels.size()) drawText(out, row_labels[r], 4, y + heights[r] / 2 + 5, 0.45, text);
    for (std::size_t c = 0; c < tiles[r].size(); ++c) {
      paste(out, tiles[r][c], x, y);
      x += widths[c] + gap;
    }
    y += heights[r] + gap;
  }
  int x = left + gap;
  for (std::size_t c = 0; c < ncols; ++c) {
    if (c < col_labels.size()) drawText(out, col_labels[c], x + 2, top - 6 + gap, 0.45, text);
    x += widths[c] + gap;
  }
  return out;
}

bool writeVideo(const std::vector<Image>& frames, double fps, const std::filesystem::path& file) {
  if (frames.empty()) throw core::Error("eval::writeVideo: no frames for " + file.string());
  const int w = frames.front().width + frames.front().width % 2, h = frames.front().height + frames.front().height % 2;
  io::AtomicPath out(file);
  const auto tmp = out.tmp().string() + ".mp4";
  for (const char* fourcc : {"avc1", "mp4v"}) {
    cv::VideoWriter vw;
    try {
      if (!vw.open(tmp, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
                   {w, h}))
        continue;
    } catch (const cv::Exception&) {
      continue;
    }
    for (const auto& f : frames) {
      if (f.width != frames.front().width || f.height != frames.front().height)
        throw core::Error("eval::writeVideo: frames differ in size for " + file.string());
      cv::Mat bgr = toBgr(f);
      if (bgr.cols != w || bgr.rows != h)
        cv::copyMakeBorder(bgr, bgr, 0, h - bgr.rows, 0, w - bgr.cols, cv::BORDER_REPLICATE);
      vw.write(bgr);
    }
    vw.release();
    std::error_code ec;
    std::filesystem::rename(tmp, out.tmp(), ec);
    if (ec) throw core::Error("eval::writeVideo: cannot write " + file.string() + ": " + ec.message());
    out.commit();
    return true;
  }
  std::filesystem::remove(tmp);
  return false;
}

}  // namespace ogm::eval
