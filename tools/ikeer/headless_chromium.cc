#include "tools/ikeer/headless_chromium.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>
#include <vector>

#include "io/error.h"

namespace ikeer::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

}  // namespace

std::string DecodeBase64(const std::string& text) {
  static int table[256];
  static const bool init = [] {
    std::fill(std::begin(table), std::end(table), -1);
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) table[static_cast<unsigned char>(a[i])] = i;
    return true;
  }();
  (void)init;
  std::string out;
  out.reserve(text.size() * 3 / 4);
  uint32_t acc = 0;
  int bits = 0;
  for (const char c : text) {
    const int v = table[static_cast<unsigned char>(c)];
    if (v < 0) continue;  // '=', whitespace
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  return out;
}

std::string HeadlessChromium::FindBinary() {
  if (const char* env = std::getenv("IKEER_CHROMIUM"); env && *env) return env;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (access(p, X_OK) == 0) return p;
  }
  throw Error(
      "headless Chromium not found (/usr/bin/chromium; tools/install-deps installs it, "
      "or set IKEER_CHROMIUM)");
}

HeadlessChromium::HeadlessChromium(const std::string& binary, int width, int height) {
  char tmpl[] = "/tmp/ikeer-chromium-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) throw Error("cannot create a Chromium profile folder in /tmp");
  profile_dir_ = tmpl;
  int to_child[2], from_child[2];
  if (pipe(to_child) != 0 || pipe(from_child) != 0) throw Error("pipe() failed");
  const std::vector<std::string> args = {
      binary,
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--use-angle=swiftshader",
      "--enable-unsafe-swiftshader",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--disable-extensions",
      "--mute-audio",
      "--autoplay-policy=no-user-gesture-required",
      "--allow-file-access-from-files",
      "--hide-scrollbars",
      "--remote-debugging-pipe",
      "--user-data-dir=" + profile_dir_,
      "--window-size=" + std::to_string(width) + "," + std::to_string(height),
      "about:blank"};
  pid_ = fork();
  if (pid_ < 0) throw Error("fork() failed");
  if (pid_ == 0) {
    // fd 3: the browser reads commands; fd 4: it writes replies.
    dup2(to_child[0], 3);
    dup2(from_child[1], 4);
    const int devnull = open("/dev/null", O_RDWR);
    dup2(devnull, 0);
    dup2(devnull, 1);
    dup2(devnull, 2);
    for (int fd = 5; fd < 1024; ++fd) close(fd);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(to_child[0]);
  close(from_child[1]);
  to_browser_ = to_child[1];
  from_browser_ = from_child[0];
  signal(SIGPIPE, SIG_IGN);

  // Attach to the page target (flat session) and size its viewport exactly.
  const json targets = Send("Target.getTargets", json::object(), "");
  std::string target_id;
  for (const json& t : targets.value("targetInfos", json::array())) {
    if (t.value("type", "") == "page") target_id = t.value("targetId", "");
  }
  if (target_id.empty()) {
    target_id = Send("Target.createTarget", {{"url", "about:blank"}}, "").value("targetId", "");
  }
  session_ = Send("Target.attachToTarget", {{"targetId", target_id}, {"flatten", true}}, "")
                 .value("sessionId", "");
  Call("Page.enable");
  Call("Runtime.enable");
  Call("Emulation.setDeviceMetricsOverride",
       {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}});
}

HeadlessChromium::~HeadlessChromium() {
  if (pid_ > 0) {
    try {
      Send("Browser.close", json::object(), "");
    } catch (...) {
    }
    int status = 0;
    for (int i = 0; i < 50 && waitpid(pid_, &status, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
  }
  if (to_browser_ >= 0) close(to_browser_);
  if (from_browser_ >= 0) close(from_browser_);
  std::error_code ec;
  if (!profile_dir_.empty()) fs::remove_all(profile_dir_, ec);
}

json HeadlessChromium::ReadMessage(double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    const size_t end = buffer_.find('\0');
    if (end != std::string::npos) {
      const std::string message = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      return json::parse(message);
    }
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0)
      throw Error("headless Chromium: no reply within " + std::to_string(timeout_s) + " s");
    pollfd p{from_browser_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left * 1000) + 1) <= 0) continue;
    char chunk[65536];
    const ssize_t n = read(from_browser_, chunk, sizeof(chunk));
    if (n <= 0) throw Error("headless Chromium exited (closed its DevTools pipe)");
    buffer_.append(chunk, static_cast<size_t>(n));
  }
}

json HeadlessChromium::Send(const std::string& method, const json& params,
                            const std::string& session) {
  const int id = next_id_++;
  json message = {{"id", id}, {"method", method}, {"params", params}};
  if (!session.empty()) message["sessionId"] = session;
  const std::string text = message.dump() + std::string(1, '\0');
  for (size_t sent = 0; sent < text.size();) {
    const ssize_t n = write(to_browser_, text.data() + sent, text.size() - sent);
    if (n <= 0) throw Error("headless Chromium: cannot send " + method + " (browser gone)");
    sent += static_cast<size_t>(n);
  }
  while (true) {
    const json reply = ReadMessage(120.0);
    if (reply.value("id", -1) != id) continue;  // an event, or another reply
    if (reply.contains("error")) {
      throw Error("headless Chromium: " + method + ": " + reply["error"].dump());
    }
    return reply.value("result", json::object());
  }
}

json HeadlessChromium::Call(const std::string& method, const json& params) {
  return Send(method, params.is_null() ? json::object() : params, session_);
}

void HeadlessChromium::Navigate(const std::string& url) { Call("Page.navigate", {{"url", url}}); }

json HeadlessChromium::Evaluate(const std::string& expression) {
  const json r =
      Call("Runtime.evaluate",
           {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
  if (r.contains("exceptionDetails")) {
    throw Error("headless Chromium: " + expression + ": " + r["exceptionDetails"].dump());
  }
  return r.value("result", json::object()).value("value", json());
}

void HeadlessChromium::WaitFor(const std::string& expression, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    json v;
    try {
      v = Evaluate("!!(" + expression + ")");
    } catch (const Error&) {
      v = false;  // the page is still loading
    }
    if (v.is_boolean() && v.get<bool>()) return;
    if (Clock::now() > deadline) {
      throw Error("headless Chromium: " + expression + " not true within " +
                  std::to_string(timeout_s) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

std::string HeadlessChromium::Screenshot() {
  const json r = Call("Page.captureScreenshot", {{"format", "png"}});
  return DecodeBase64(r.value("data", ""));
}

}  // namespace ikeer::cli
