#pragma once
// An 8-bit RGBA image, rows top-down, and the few operations reports need. OpenCV stays
// inside eval/ (no OpenCV type in a public header).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ogm::eval {

using Rgb = std::array<std::uint8_t, 3>;

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< width * height * 4, row 0 at the top

  Image() = default;
  Image(int w, int h, Rgb fill = {0, 0, 0});
  bool empty() const { return width == 0 || height == 0; }
  const std::uint8_t* at(int x, int y) const { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
  std::uint8_t* at(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
  Rgb rgb(int x, int y) const { return {at(x, y)[0], at(x, y)[1], at(x, y)[2]}; }
};

/// Write a PNG atomically (temporary name, then rename); deterministic bytes. Throws
/// core::Error naming the file when it cannot be written.
void writePng(const Image& img, const std::filesystem::path& file);
/// Read a PNG (or any format OpenCV reads) as RGBA; throws core::Error when unreadable.
Image readPng(const std::filesystem::path& file);

/// `src` copied into `dst` with its top-left corner at (x, y) (clipped).
void paste(Image& dst, const Image& src, int x, int y);
/// Text in `colour` with its baseline-left corner at (x, y) (OpenCV Hershey simplex font).
void drawText(Image& img, const std::string& text, int x, int y, double scale = 0.5, Rgb colour = {255, 255, 255});

/// Grid of tiles: tiles[row][col], all tiles of one column the same width and of one row
/// the same height expected (smaller ones are top-left aligned), `gap` px between tiles,
/// `left` px of labels on the left (row_labels), `top` px of labels on top (col_labels).
Image tileGrid(const std::vector<std::vector<Image>>& tiles, const std::vector<std::string>& row_labels,
               const std::vector<std::string>& col_labels, int gap = 4, int left = 0, int top = 0,
               Rgb background = {255, 255, 255}, Rgb text = {0, 0, 0});

/// Write frames as a video (MP4: H.264 if OpenCV's FFmpeg has it, else MPEG-4 part 2)
/// atomically. All frames must have the first frame's size. Returns false if no video
/// writer could be opened (the caller may fall back), throws core::Error on bad input.
bool writeVideo(const std::vector<Image>& frames, double fps, const std::filesystem::path& file);

}  // namespace ogm::eval
