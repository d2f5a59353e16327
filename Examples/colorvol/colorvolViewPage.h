/*=========================================================================
 *
 *  colorvol view: the page's files (view/), built into the tool so that it serves them with no
 *  file system access and no network.
 *
 *=========================================================================*/
#ifndef colorvolViewPage_h
#define colorvolViewPage_h

#include <string>
#include <vector>

namespace colorvol
{
struct ViewPageFile
{
  std::string path; // as the page requests it: /index.html, /view.js, /view.css
  std::string type; // its Content-Type
  std::string content;
};

/** The page's files (generated from view/ by EmbedViewPage.cmake). */
const std::vector<ViewPageFile> &
ViewPageFiles();
} // namespace colorvol

#endif
