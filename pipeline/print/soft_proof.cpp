#include "pipeline/print/soft_proof.h"

#include <lcms2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <system_error>
#include <type_traits>
#include <vector>

#include <opencv2/core/utility.hpp>

namespace cs {
namespace {

namespace fs = std::filesystem;

// lcms reports errors through a per-context handler; the context's user data is the sink.
void collect_lcms_error(cmsContext context, cmsUInt32Number /*code*/, const char* text) {
  auto* sink = static_cast<std::string*>(cmsGetContextUserData(context));
  if (sink != nullptr && sink->empty() && text != nullptr) *sink = text;
}

struct ContextDeleter {
  void operator()(cmsContext c) const { cmsDeleteContext(c); }
};
struct ProfileDeleter {
  void operator()(void* p) const { cmsCloseProfile(p); }
};
struct TransformDeleter {
  void operator()(void* t) const { cmsDeleteTransform(t); }
};
using Context = std::unique_ptr<std::remove_pointer_t<cmsContext>, ContextDeleter>;
using Profile = std::unique_ptr<void, ProfileDeleter>;
using Transform = std::unique_ptr<void, TransformDeleter>;

std::string lcms_message(const std::string& what, const std::string& lcms_error) {
  return lcms_error.empty() ? what : what + ": " + lcms_error;
}

std::string profile_description(cmsHPROFILE profile, const fs::path& path) {
  std::array<char, 256> text{};
  if (cmsGetProfileInfoASCII(profile, cmsInfoDescription, "en", "US", text.data(), text.size()) >
      1) {
    std::string name(text.data());
    name.erase(name.find_last_not_of(" \t") + 1);  // some profiles pad the tag with blanks
    if (!name.empty()) return name;
  }
  return path.filename().string();
}

// Opens `path` as the printer profile; a null profile and `error` set when it cannot be used.
Profile open_printer_profile(cmsContext context, const fs::path& path, const std::string& sink,
                             std::string& error) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    error = "ICC profile not found: " + path.string();
    return nullptr;
  }
  if (!fs::is_regular_file(path, ec)) {
    error = "ICC profile is not a file: " + path.string();
    return nullptr;
  }
  Profile profile(cmsOpenProfileFromFileTHR(context, path.c_str(), "r"));
  if (!profile) {
    error = lcms_message("cannot read ICC profile " + path.string(), sink);
    return nullptr;
  }
  const cmsProfileClassSignature cls = cmsGetDeviceClass(profile.get());
  const cmsColorSpaceSignature space = cmsGetColorSpace(profile.get());
  if (cls == cmsSigLinkClass || cls == cmsSigAbstractClass || cls == cmsSigNamedColorClass ||
      space == cmsSigLabData || space == cmsSigXYZData) {
    error = "ICC profile is not a device (printer) profile: " + path.string();
    return nullptr;
  }
  return profile;
}

// The boost of the header comment, on V4-encoded 16-bit Lab (what lcms samples CLUTs with).
int boost_sampler(const cmsUInt16Number in[], cmsUInt16Number out[], void* cargo) {
  const double boost = *static_cast<const double*>(cargo);
  cmsCIELab lab;
  cmsLabEncoded2Float(&lab, in);
  const double l = std::clamp(lab.L, 0.0, 100.0) / 100.0;
  lab.L = 100.0 * std::pow(l, 1.0 / (1.0 + boost));
  lab.a *= 1.0 + boost;
  lab.b *= 1.0 + boost;
  cmsFloat2LabEncoded(out, &lab);
  return TRUE;
}

// An abstract (Lab -> Lab) profile holding the boost as a 3D table, as lcms's own
// cmsCreateBCHSWabstractProfile does for its brightness/saturation adjustment.
Profile make_boost_profile(cmsContext context, double boost) {
  constexpr cmsUInt32Number kGridPoints = 33;
  Profile profile(cmsCreateProfilePlaceholder(context));
  std::unique_ptr<cmsPipeline, decltype(&cmsPipelineFree)> lut(cmsPipelineAlloc(context, 3, 3),
                                                               &cmsPipelineFree);
  if (!profile || !lut) return nullptr;
  cmsSetProfileVersion(profile.get(), 4.3);
  cmsSetDeviceClass(profile.get(), cmsSigAbstractClass);
  cmsSetColorSpace(profile.get(), cmsSigLabData);
  cmsSetPCS(profile.get(), cmsSigLabData);
  cmsStage* clut = cmsStageAllocCLut16bit(context, kGridPoints, 3, 3, nullptr);
  if (clut == nullptr) return nullptr;
  double cargo = boost;
  if (!cmsStageSampleCLut16bit(clut, boost_sampler, &cargo, 0) ||
      !cmsPipelineInsertStage(lut.get(), cmsAT_END, clut)) {
    cmsStageFree(clut);  // not owned by the pipeline
    return nullptr;
  }
  if (!cmsWriteTag(profile.get(), cmsSigMediaWhitePointTag, cmsD50_XYZ()) ||
      !cmsWriteTag(profile.get(), cmsSigAToB0Tag, lut.get())) {
    return nullptr;
  }
  return profile;
}

// `bpc_links`: black point compensation on the links into the first bpc_links profiles.
Transform make_transform(cmsContext context, std::vector<cmsHPROFILE> chain,
                         std::vector<cmsUInt32Number> intents, std::size_t bpc_links,
                         cmsUInt32Number input_format, cmsUInt32Number output_format) {
  std::vector<cmsBool> bpc(chain.size(), FALSE);
  std::fill_n(bpc.begin(), std::min(bpc_links, bpc.size()), TRUE);
  std::vector<cmsFloat64Number> adaptation(chain.size(), 1.0);
  return Transform(cmsCreateExtendedTransform(
      context, static_cast<cmsUInt32Number>(chain.size()), chain.data(), bpc.data(), intents.data(),
      adaptation.data(), nullptr, 0, input_format, output_format, 0));
}

struct Transforms {
  Transform proof;   // BGR_8 -> BGR_8: the soft proof, boost included
  Transform lab_in;  // BGR_8 -> Lab 16-bit (V4 encoding): the boosted input colour; null: no boost
  Transform lab;     // BGR_8 -> Lab 16-bit: a proofed (or unboosted input) colour
};

std::string build_transforms(cmsContext context, cmsHPROFILE printer, double boost,
                             const std::string& sink, Transforms& out) {
  const Profile srgb(cmsCreate_sRGBProfileTHR(context));
  const Profile lab(cmsCreateLab4ProfileTHR(context, nullptr));  // D50
  const Profile boost_profile = boost > 0 ? make_boost_profile(context, boost) : nullptr;
  if (!srgb || !lab || (boost > 0 && !boost_profile)) {
    return lcms_message("cannot create the built-in sRGB/Lab/boost profiles", sink);
  }
  constexpr cmsUInt32Number kP = INTENT_PERCEPTUAL;
  constexpr cmsUInt32Number kRC = INTENT_RELATIVE_COLORIMETRIC;
  // The perceptual leg into the printer gets black point compensation (as ICC v4 perceptual
  // rendering implies): sRGB black goes to the printer's black and the shadows are compressed
  // instead of clipped. Generic profiles such as Ghostscript's SWOP one carry a single table for
  // all intents, so without it every colour darker than the printer's black would print alike.
  std::vector<cmsHPROFILE> proof{srgb.get(), printer, printer, srgb.get()};
  std::vector<cmsUInt32Number> proof_intents{kP, kP, kRC, kRC};
  std::vector<cmsHPROFILE> to_lab{srgb.get(), lab.get()};
  std::vector<cmsUInt32Number> to_lab_intents{kRC, kRC};
  out.lab = make_transform(context, to_lab, to_lab_intents, 0, TYPE_BGR_8, TYPE_Lab_16);
  if (boost_profile) {
    proof.insert(proof.begin() + 1, boost_profile.get());
    proof_intents.insert(proof_intents.begin(), kP);
    to_lab.insert(to_lab.begin() + 1, boost_profile.get());
    to_lab_intents.insert(to_lab_intents.begin(), kRC);
    out.lab_in = make_transform(context, to_lab, to_lab_intents, 0, TYPE_BGR_8, TYPE_Lab_16);
  }
  const std::size_t printer_as_output = boost_profile ? 3 : 2;
  out.proof =
      make_transform(context, proof, proof_intents, printer_as_output, TYPE_BGR_8, TYPE_BGR_8);
  if (!out.proof || !out.lab || (boost_profile && !out.lab_in)) {
    return lcms_message("cannot build the soft-proof transform", sink);
  }
  return {};
}

// CIE76 Delta E between two V4-encoded 16-bit Lab colours (L = v * 100 / 65535,
// a, b = v / 257 - 128: the offsets cancel).
double delta_e_lab16(const cmsUInt16Number* x, const cmsUInt16Number* y) {
  const double dl = (double(x[0]) - double(y[0])) * (100.0 / 65535.0);
  const double da = (double(x[1]) - double(y[1])) / 257.0;
  const double db = (double(x[2]) - double(y[2])) / 257.0;
  return std::sqrt(dl * dl + da * da + db * db);
}

// Proofs rows [begin, end) of `bgr` into `proofed`; returns the sum of their texels' dE.
double proof_rows(const Transforms& xf, const cv::Mat& bgr, cv::Mat& proofed, int begin, int end) {
  const auto cols = static_cast<cmsUInt32Number>(bgr.cols);
  std::vector<cmsUInt16Number> lab_in(3 * static_cast<std::size_t>(bgr.cols));
  std::vector<cmsUInt16Number> lab_out(lab_in.size());
  cmsHTRANSFORM lab_in_xf = xf.lab_in ? xf.lab_in.get() : xf.lab.get();
  double sum = 0;
  for (int r = begin; r < end; ++r) {
    cmsDoTransform(xf.proof.get(), bgr.ptr(r), proofed.ptr(r), cols);
    cmsDoTransform(lab_in_xf, bgr.ptr(r), lab_in.data(), cols);
    cmsDoTransform(xf.lab.get(), proofed.ptr(r), lab_out.data(), cols);
    for (std::size_t i = 0; i < lab_in.size(); i += 3) {
      sum += delta_e_lab16(&lab_in[i], &lab_out[i]);
    }
  }
  return sum;
}

// Row stripes in parallel: one lcms transform may be shared between threads (since lcms 2.8
// each call keeps its 1-pixel cache on its own stack). The per-stripe sums are added in order,
// so the mean does not depend on the thread count.
double proof_image(const Transforms& xf, const cv::Mat& bgr, cv::Mat& proofed) {
  constexpr int kRowsPerStripe = 32;
  const int stripes = (bgr.rows + kRowsPerStripe - 1) / kRowsPerStripe;
  std::vector<double> sums(static_cast<std::size_t>(stripes), 0.0);
  cv::parallel_for_(cv::Range(0, stripes), [&](const cv::Range& range) {
    for (int s = range.start; s < range.end; ++s) {
      const int begin = s * kRowsPerStripe;
      sums[static_cast<std::size_t>(s)] =
          proof_rows(xf, bgr, proofed, begin, std::min(bgr.rows, begin + kRowsPerStripe));
    }
  });
  return std::accumulate(sums.begin(), sums.end(), 0.0) / static_cast<double>(bgr.total());
}

}  // namespace

fs::path default_cmyk_profile() {
  std::error_code ec;
  const fs::path debian12 = "/usr/share/color/icc/ghostscript/default_cmyk.icc";  // libgs-common
  if (fs::is_regular_file(debian12, ec)) return debian12;
  // Older Ghostscript layouts: /usr/share/ghostscript/<version>/iccprofiles/default_cmyk.icc.
  for (fs::directory_iterator it("/usr/share/ghostscript", ec), end; !ec && it != end;
       it.increment(ec)) {
    const fs::path candidate = it->path() / "iccprofiles" / "default_cmyk.icc";
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  return {};
}

SoftProofResult soft_proof_texture(const cv::Mat& bgr, const SoftProofOptions& options) {
  SoftProofResult result;
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    result.error = "soft proof needs a non-empty CV_8UC3 BGR texture";
    return result;
  }
  const fs::path path = options.icc_profile.empty() ? default_cmyk_profile() : options.icc_profile;
  if (path.empty()) {
    result.error = "no ICC profile given and no default CMYK profile installed (libgs-common)";
    return result;
  }
  std::string sink;  // lcms's first error message, if any
  const Context context(cmsCreateContext(nullptr, &sink));
  if (!context) {
    result.error = "cannot create a LittleCMS context";
    return result;
  }
  cmsSetLogErrorHandlerTHR(context.get(), collect_lcms_error);
  const Profile printer = open_printer_profile(context.get(), path, sink, result.error);
  if (!printer) return result;
  Transforms xf;
  const double boost =
      std::isfinite(options.colour_boost) ? std::clamp(options.colour_boost, 0.0, 1.0) : 0.0;
  result.error = build_transforms(context.get(), printer.get(), boost, sink, xf);
  if (!result.error.empty()) return result;
  result.profile_name = profile_description(printer.get(), path);
  result.texture.create(bgr.size(), CV_8UC3);
  result.mean_dE_to_gamut = proof_image(xf, bgr, result.texture);
  return result;
}

}  // namespace cs
