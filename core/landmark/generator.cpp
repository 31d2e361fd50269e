#include "zenith/landmark/generator.hpp"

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

std::string DrawingToSvg(const Drawing& d) {
  std::ostringstream out;
  const double mm = 1000.0;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << Num(d.width_m * mm)
      << "mm\" height=\"" << Num(d.height_m * mm) << "mm\" viewBox=\"0 0 " << Num(d.width_m * mm)
      << " " << Num(d.height_m * mm)
      << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (const auto& c : d.circles) {
    out << "<circle cx=\"" << Num(c.cx_m * mm) << "\" cy=\"" << Num(c.cy_m * mm) << "\" r=\""
        << Num(c.r_m * mm) << "\" fill=\"black\"/>\n";
  }
  for (const auto& l : d.lines) {
    out << "<line x1=\"" << Num(l.x0_m * mm) << "\" y1=\"" << Num(l.y0_m * mm) << "\" x2=\""
        << Num(l.x1_m * mm) << "\" y2=\"" << Num(l.y1_m * mm)
        << "\" stroke=\"black\" stroke-width=\"" << Num(l.width_m * mm)
        << "\" stroke-linecap=\"round\"/>\n";
  }
  for (const auto& t : d.texts) {
    out << "<text x=\"" << Num(t.x_m * mm) << "\" y=\"" << Num(t.y_m * mm)
        << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"" << Num(t.size_m * mm)
        << "\">" << t.text << "</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

std::string DrawingsToPdf(const std::vector<Drawing>& pages) {
  constexpr double kPointsPerMetre = 72.0 / 0.0254;
  constexpr double kBezierCircle = 0.5522847498;
  std::vector<std::string> objects;  // objects 1..N; 1 catalog, 2 pages, 3 font
  objects.push_back("<< /Type /Catalog /Pages 2 0 R >>");
  objects.push_back("");  // pages, filled below
  objects.push_back("<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>");
  std::string kids;
  for (const auto& d : pages) {
    const double H = d.height_m * kPointsPerMetre;
    const auto X = [&](double x) { return Num(x * kPointsPerMetre); };
    const auto Y = [&](double y) { return Num(H - y * kPointsPerMetre); };
    std::ostringstream s;
    s << "0 g 0 G 1 J\n";
    for (const auto& c : d.circles) {
      const double k = kBezierCircle * c.r_m;
      const double x = c.cx_m, y = c.cy_m, r = c.r_m;
      s << X(x + r) << " " << Y(y) << " m\n"
        << X(x + r) << " " << Y(y + k) << " " << X(x + k) << " " << Y(y + r) << " " << X(x) << " "
        << Y(y + r) << " c\n"
        << X(x - k) << " " << Y(y + r) << " " << X(x - r) << " " << Y(y + k) << " " << X(x - r)
        << " " << Y(y) << " c\n"
        << X(x - r) << " " << Y(y - k) << " " << X(x - k) << " " << Y(y - r) << " " << X(x) << " "
        << Y(y - r) << " c\n"
        << X(x + k) << " " << Y(y - r) << " " << X(x + r) << " " << Y(y - k) << " " << X(x + r)
        << " " << Y(y) << " c\nf\n";
    }
    for (const auto& l : d.lines) {
      s << Num(l.width_m * kPointsPerMetre) << " w " << X(l.x0_m) << " " << Y(l.y0_m) << " m "
        << X(l.x1_m) << " " << Y(l.y1_m) << " l S\n";
    }
    for (const auto& t : d.texts) {
      std::string escaped;
      for (char ch : t.text) {
        if (ch == '(' || ch == ')' || ch == '\\') escaped += '\\';
        escaped += ch;
      }
      s << "BT /F1 " << Num(t.size_m * kPointsPerMetre) << " Tf " << X(t.x_m) << " " << Y(t.y_m)
        << " Td (" << escaped << ") Tj ET\n";
    }
    const std::string content = s.str();
    const std::size_t content_id = objects.size() + 2;  // page is objects.size() + 1
    objects.push_back("<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " +
                      Num(d.width_m * kPointsPerMetre) + " " + Num(H) +
                      "] /Resources << /Font << /F1 3 0 R >> >> /Contents " +
                      std::to_string(content_id) + " 0 R >>");
    kids += std::to_string(objects.size()) + " 0 R ";
    objects.push_back("<< /Length " + std::to_string(content.size()) + " >>\nstream\n" + content +
                      "endstream");
  }
  objects[1] =
      "<< /Type /Pages /Kids [" + kids + "] /Count " + std::to_string(pages.size()) + " >>";
  std::string pdf = "%PDF-1.4\n";
  std::vector<std::size_t> offsets;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += std::to_string(i + 1) + " 0 obj\n" + objects[i] + "\nendobj\n";
  }
  const std::size_t xref = pdf.size();
  pdf += "xref\n0 " + std::to_string(objects.size() + 1) + "\n0000000000 65535 f \n";
  for (std::size_t offset : offsets) {
    char entry[32];
    std::snprintf(entry, sizeof entry, "%010zu 00000 n \n", offset);
    pdf += entry;
  }
  pdf += "trailer\n<< /Size " + std::to_string(objects.size() + 1) +
         " /Root 1 0 R >>\nstartxref\n" + std::to_string(xref) + "\n%%EOF\n";
  return pdf;
}

cv::Mat DrawingToImage(const Drawing& d, double dpi) {
  const double px_per_m = dpi / 0.0254;
  cv::Mat image(static_cast<int>(std::lround(d.height_m * px_per_m)),
                static_cast<int>(std::lround(d.width_m * px_per_m)), CV_8UC1, cv::Scalar(255));
  constexpr int kShift = 4;
  const auto P = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(x * px_per_m * (1 << kShift))),
                     static_cast<int>(std::lround(y * px_per_m * (1 << kShift))));
  };
  for (const auto& c : d.circles) {
    cv::circle(image, P(c.cx_m, c.cy_m),
               static_cast<int>(std::lround(c.r_m * px_per_m * (1 << kShift))), cv::Scalar(0),
               cv::FILLED, cv::LINE_AA, kShift);
  }
  for (const auto& l : d.lines) {
    cv::line(image, P(l.x0_m, l.y0_m), P(l.x1_m, l.y1_m), cv::Scalar(0),
             std::max(1, static_cast<int>(std::lround(l.width_m * px_per_m))), cv::LINE_AA, kShift);
  }
  for (const auto& t : d.texts) {
    // Hershey simplex capitals are about 22 units tall at scale 1.
    const double scale = t.size_m * px_per_m / 30.0;
    cv::putText(image, t.text,
                cv::Point(static_cast<int>(t.x_m * px_per_m), static_cast<int>(t.y_m * px_per_m)),
                cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0),
                std::max(1, static_cast<int>(scale * 1.5)), cv::LINE_AA);
  }
  return image;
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
