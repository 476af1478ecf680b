// web_assets.hpp: the dashboard's own pages, script and style sheet (services/dashboard/web/),
// embedded into the executable at build time (EmbedAssets.cmake), so nothing is fetched at run time.
#pragma once

#include <span>
#include <string_view>

namespace phm::dashboard {

struct WebAsset {
  std::string_view name;  // file name under web/, e.g. "fleet.html"
  std::string_view content_type;
  std::string_view body;
};

std::span<const WebAsset> web_assets();
// The asset of that name; nullptr when there is none.
const WebAsset* find_web_asset(std::string_view name);

}  // namespace phm::dashboard
