#include "zenith/landmark/generator.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "zenith/io/error.hpp"

namespace zenith {

namespace {

void AddArrow(Drawing& d, double x0, double y0, double x1, double y1, double width, double head) {
  d.lines.push_back({x0, y0, x1, y1, width});
  const double angle = std::atan2(y1 - y0, x1 - x0);
  for (double side : {+1.0, -1.0}) {
    const double a = angle + M_PI + side * 0.45;
    d.lines.push_back({x1, y1, x1 + head * std::cos(a), y1 + head * std::sin(a), width});
  }
}

void Append(Drawing& page, const Drawing& label, double dx, double dy) {
  for (auto c : label.circles) page.circles.push_back({c.cx_m + dx, c.cy_m + dy, c.r_m});
  for (auto t : label.texts) page.texts.push_back({t.x_m + dx, t.y_m + dy, t.size_m, t.text});
  for (auto l : label.lines)
    page.lines.push_back({l.x0_m + dx, l.y0_m + dy, l.x1_m + dx, l.y1_m + dy, l.width_m});
}

std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4f", v);
  return buffer;
}

}  // namespace

Drawing DrawLandmark(int id, const LandmarkType& type, const std::string& type_name) {
  const double p = type.pitch_m, r = type.dot_diameter_m / 2;
  const double margin = std::max(0.2 * p, 0.008);  // the default type fits A4 and letter
  const double text_size = std::clamp(0.18 * p, 0.003, 0.012);
  Drawing d;
  d.width_m = 3 * p + 2 * r + 2 * margin;
  d.height_m = 3 * p + 2 * r + 2 * margin + 1.8 * text_size;
  const double x0 = margin + r, y0 = margin + r;  // centre of cell (0, 0)
  const std::uint16_t pattern = EncodePattern(id, type.mirrored);
  for (int k = 0; k < kCellCount; ++k) {
    if (!(pattern & (1u << k))) continue;
    const Cell c = CellOfBit(k);
    d.circles.push_back({x0 + c.x * p, y0 + c.y * p, r});
  }
  const double thin = 0.0003, head = std::min(0.25 * margin, 0.004);
  // +X along the bottom, +Y down the left side, both outside the grid.
  const double below = y0 + 3 * p + r + 0.35 * margin, left = x0 - r - 0.35 * margin;
  AddArrow(d, x0, below, x0 + 3 * p, below, 2 * thin, head);
  AddArrow(d, left, y0, left, y0 + 3 * p, 2 * thin, head);
  d.texts.push_back({x0 + 3 * p + 0.6 * head, below + 0.35 * text_size, 0.8 * text_size, "X"});
  d.texts.push_back({left - 0.3 * text_size, y0 + 3 * p + 1.1 * text_size, 0.8 * text_size, "Y"});
  std::ostringstream label;
  label << "ID " << id << "  " << type_name << "  pitch " << std::lround(p * 1000) << " mm"
        << (type.mirrored ? "  mirrored" : "");
  d.texts.push_back({margin, d.height_m - 0.6 * text_size, text_size, label.str()});
  // Cutting frame.
  const double w = d.width_m, h = d.height_m;
  d.lines.push_back({0, 0, w, 0, thin});
  d.lines.push_back({w, 0, w, h, thin});
  d.lines.push_back({w, h, 0, h, thin});
  d.lines.push_back({0, h, 0, 0, thin});
  return d;
}

std::vector<Drawing> DrawSheets(const std::vector<int>& ids, const LandmarkType& type,
                                const std::string& type_name, Paper paper) {
  const double page_w = paper == Paper::kA4 ? 0.210 : 0.2159;
  const double page_h = paper == Paper::kA4 ? 0.297 : 0.2794;
  const double page_margin = 0.010;
  std::vector<Drawing> pages;
  if (ids.empty()) return pages;
  const Drawing probe = DrawLandmark(ids.front(), type, type_name);
  const int columns = static_cast<int>((page_w - 2 * page_margin) / probe.width_m);
  const int rows = static_cast<int>((page_h - 2 * page_margin) / probe.height_m);
  if (columns < 1 || rows < 1) {
    throw InputError("landmark of type '" + type_name + "' (" + Num(probe.width_m * 1000) + " x " +
                     Num(probe.height_m * 1000) + " mm) does not fit on the paper");
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const int slot = static_cast<int>(i % static_cast<std::size_t>(columns * rows));
    if (slot == 0) pages.push_back(Drawing{page_w, page_h, {}, {}, {}});
    Append(pages.back(), DrawLandmark(ids[i], type, type_name),
           page_margin + (slot % columns) * probe.width_m,
           page_margin + (slot / columns) * probe.height_m);
  }
  return pages;
}

namespace {

constexpr double kPointsPerMetre = 72.0 / 0.0254;

// Paints the drawing, in metres, on a surface whose user space is scaled to metres: a
// white page, the dots filled black, the marks stroked with round caps, the text.
void Paint(cairo_t* cr, const Drawing& d) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  for (const auto& c : d.circles) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, c.cx_m, c.cy_m, c.r_m, 0, 2 * M_PI);
  }
  cairo_fill(cr);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (const auto& l : d.lines) {
    cairo_set_line_width(cr, l.width_m);
    cairo_move_to(cr, l.x0_m, l.y0_m);
    cairo_line_to(cr, l.x1_m, l.y1_m);
    cairo_stroke(cr);
  }
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  for (const auto& t : d.texts) {
    cairo_set_font_size(cr, t.size_m);
    cairo_move_to(cr, t.x_m, t.y_m);
    cairo_show_text(cr, t.text.c_str());
  }
}

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// Paints every page onto a vector surface (SVG: one page) whose user space has
// units_per_metre, and returns the document.
template <typename CreateSurface>
std::string VectorDocument(const std::vector<Drawing>& pages, const char* format,
                           double units_per_metre, CreateSurface&& create) {
  std::string document;
  cairo_surface_t* surface = create(&document);
  cairo_t* cr = cairo_create(surface);
  for (const Drawing& page : pages) {
    if (cairo_surface_get_type(surface) == CAIRO_SURFACE_TYPE_PDF)
      cairo_pdf_surface_set_size(surface, page.width_m * units_per_metre,
                                 page.height_m * units_per_metre);
    cairo_save(cr);
    cairo_scale(cr, units_per_metre, units_per_metre);
    Paint(cr, page);
    cairo_restore(cr);
    cairo_show_page(cr);
  }
  const cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t surface_status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  for (const cairo_status_t s : {status, surface_status})
    if (s != CAIRO_STATUS_SUCCESS)
      throw InputError(std::string(format) + " drawing failed: " + cairo_status_to_string(s));
  return document;
}

}  // namespace

std::string DrawingToSvg(const Drawing& d) {
  // Millimetres: the SVG's width and height carry the unit, its user space is in them.
  constexpr double kMillimetresPerMetre = 1000.0;
  return VectorDocument({d}, "SVG", kMillimetresPerMetre, [&](std::string* out) {
    cairo_surface_t* surface = cairo_svg_surface_create_for_stream(
        AppendToString, out, d.width_m * kMillimetresPerMetre, d.height_m * kMillimetresPerMetre);
    cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_MM);
    return surface;
  });
}

std::string DrawingsToPdf(const std::vector<Drawing>& pages) {
  if (pages.empty()) throw InputError("PDF: no pages to write");
  return VectorDocument(pages, "PDF", kPointsPerMetre, [&](std::string* out) {
    return cairo_pdf_surface_create_for_stream(AppendToString, out,
                                               pages.front().width_m * kPointsPerMetre,
                                               pages.front().height_m * kPointsPerMetre);
  });
}

cv::Mat DrawingToImage(const Drawing& d, double dpi) {
  const double px_per_m = dpi / 0.0254;
  const int width = static_cast<int>(std::lround(d.width_m * px_per_m));
  const int height = static_cast<int>(std::lround(d.height_m * px_per_m));
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, px_per_m, px_per_m);
  Paint(cr, d);
  const cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  cv::Mat grey;
  if (status == CAIRO_STATUS_SUCCESS) {
    // Black on white: any one channel of the RGB24 pixels is the grey.
    const cv::Mat rgb(height, width, CV_8UC4, cairo_image_surface_get_data(surface),
                      static_cast<std::size_t>(cairo_image_surface_get_stride(surface)));
    cv::extractChannel(rgb, grey, 1);
  }
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    throw InputError(std::string("PNG drawing failed: ") + cairo_status_to_string(status));
  return grey;
}

namespace {

std::uint32_t Crc32(const unsigned char* data, std::size_t size, std::uint32_t crc = 0xFFFFFFFFu) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return crc;
}

void PutBigEndian(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>((v >> shift) & 0xFF));
}

}  // namespace

std::string EncodePngWithDpi(const cv::Mat& image, double dpi) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw InputError("PNG encoding failed");
  std::string bytes(png.begin(), png.end());
  // The PNG signature (8 bytes) and IHDR chunk (25 bytes) come first; pHYs follows IHDR.
  const auto pixels_per_metre = static_cast<std::uint32_t>(std::lround(dpi / 0.0254));
  std::string chunk = "pHYs";
  PutBigEndian(chunk, pixels_per_metre);
  PutBigEndian(chunk, pixels_per_metre);
  chunk.push_back(1);  // unit: metre
  std::string framed;
  PutBigEndian(framed, 9);
  framed += chunk;
  PutBigEndian(framed, Crc32(reinterpret_cast<const unsigned char*>(chunk.data()), chunk.size()) ^
                           0xFFFFFFFFu);
  bytes.insert(33, framed);
  return bytes;
}

}  // namespace zenith
