// The scene renderer: a ball seen head-on fills the image centre with its colour and is lit on
// the light's side; the sky shows above the horizon; a PNG round-trips its size.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "engine/algorithms.hpp"
#include "tools/renderer.hpp"

namespace safehands {
namespace {

Model ball_over_ground() {
  ModelBuilder b;
  GeomSpec ground;
  ground.name = "ground";
  ground.type = GeomType::kPlane;
  b.add_geom(ground);
  BodySpec s;
  s.name = "ball";
  s.pos = {0, 0, 0.5};
  s.joint.type = JointType::kFree;
  s.joint.name = "ball_free";
  s.mass = 1;
  s.inertia = {0.01, 0.01, 0.01, 0, 0, 0};
  const int body = b.add_body(s);
  GeomSpec g;
  g.name = "ball";
  g.body = body;
  g.type = GeomType::kSphere;
  g.size = {0.1, 0, 0};
  g.tag = "object";
  b.add_geom(g);
  return b.compile();
}

TEST(Renderer, BallInTheMiddleSkyAboveGroundBelow) {
  const Model m = ball_over_ground();
  Data<double> d(m, 1);
  forward_kinematics(m, d, 0);
  Camera cam;
  cam.eye = {2, 0, 0.5};
  cam.target = {0, 0, 0.5};
  cam.fov_deg = 30;
  const Image img = render(m, d, cam, 64, 48);
  auto px = [&](int x, int y, int c) { return int(img.rgb[(static_cast<size_t>(y) * img.width + x) * 3 + c]); };
  // centre: the orange object colour (red > green > blue)
  EXPECT_GT(px(32, 24, 0), px(32, 24, 1));
  EXPECT_GT(px(32, 24, 1), px(32, 24, 2));
  // top row: sky (bright, bluish); bottom row: ground (grey, not sky)
  EXPECT_GT(px(2, 0, 2), 200);
  EXPECT_GE(px(2, 0, 2), px(2, 0, 0));
  EXPECT_LT(px(2, 47, 2), 240);
  EXPECT_NEAR(px(2, 47, 0), px(2, 47, 2), 20);
  // the light comes from +z: the ball's upper half is brighter than its lower half
  EXPECT_GT(px(32, 20, 0), px(32, 29, 0));

  const auto path = std::filesystem::temp_directory_path() / "safehands_renderer_test.png";
  write_png(path.string(), img);
  EXPECT_GT(std::filesystem::file_size(path), 100u);
  std::FILE* f = std::fopen(path.string().c_str(), "rb");
  ASSERT_TRUE(f);
  unsigned char header[24];
  ASSERT_EQ(std::fread(header, 1, 24, f), 24u);
  std::fclose(f);
  EXPECT_EQ(header[1], 'P');
  EXPECT_EQ((header[16] << 24) | (header[17] << 16) | (header[18] << 8) | header[19], 64) << "IHDR width";
  EXPECT_EQ((header[20] << 24) | (header[21] << 16) | (header[22] << 8) | header[23], 48) << "IHDR height";
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", img), std::runtime_error);
}

}  // namespace
}  // namespace safehands
