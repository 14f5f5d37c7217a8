// A headless Chromium driven over the DevTools protocol (CDP) through a pipe
// (--remote-debugging-pipe: commands on the child's fd 3, replies and events on fd 4, each a
// JSON message ended by a NUL byte). No port is opened and nothing is fetched from the network.
// `ikeer render` uses it to step the viewer page frame by frame and take screenshots.
//
//   HeadlessChromium browser(HeadlessChromium::FindBinary(), 1280, 720);
//   browser.Navigate("file:///tmp/view.html#frame=0");
//   browser.WaitFor("window.ikeerView && ikeerView.ready", 30.0);
//   browser.Evaluate("ikeerView.setFrame(12)");
//   const std::string png = browser.Screenshot();
//
// The browser runs with a fresh profile folder (removed on destruction), software WebGL and every
// background service off. Errors (a missing binary, the browser exiting, a CDP error reply, a
// timeout) throw ikeer::Error naming what was asked.
#pragma once

#include <sys/types.h>
#include <nlohmann/json.hpp>
#include <string>

namespace ikeer::cli {

class HeadlessChromium {
 public:
  // $IKEER_CHROMIUM, then /usr/bin/chromium (Debian's package; tools/install-deps installs it).
  static std::string FindBinary();

  HeadlessChromium(const std::string& binary, int width, int height);
  ~HeadlessChromium();
  HeadlessChromium(const HeadlessChromium&) = delete;
  HeadlessChromium& operator=(const HeadlessChromium&) = delete;

  // A CDP command on the page's session; returns its `result`.
  nlohmann::json Call(const std::string& method, const nlohmann::json& params = {});
  void Navigate(const std::string& url);
  // Runtime.evaluate (awaiting promises); returns the value; throws on a JS exception.
  nlohmann::json Evaluate(const std::string& expression);
  // Polls `expression` until it is true; throws after `timeout_s`.
  void WaitFor(const std::string& expression, double timeout_s);
  // PNG bytes of the viewport.
  std::string Screenshot();

 private:
  nlohmann::json Send(const std::string& method, const nlohmann::json& params,
                      const std::string& session);
  nlohmann::json ReadMessage(double timeout_s);

  pid_t pid_ = -1;
  int to_browser_ = -1;    // our end of the child's fd 3
  int from_browser_ = -1;  // our end of the child's fd 4
  std::string buffer_;
  std::string profile_dir_;
  std::string session_;
  int next_id_ = 1;
};

// Standard base64 decoding (CDP returns screenshots so).
std::string DecodeBase64(const std::string& text);

}  // namespace ikeer::cli
