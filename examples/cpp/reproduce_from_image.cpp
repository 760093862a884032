// reproduce_from_image MODEL IMAGE [DEPTH.npy]
//
// What a controller does with a model `genlfd train` learnt: load it, find its frames in a camera
// image (and depth, for a model trained with depth), regress the path, print it as CSV
// (t,x,y,z,g[,yaw]: seconds, metres, gripper 0-1, radians). Which frames were seen and which
// were inferred through their object goes to stderr. Exit codes: 0 ok, 1 genlfd error (the
// message says what and why, e.g. an object not found), 2 usage.
#include <genlfd/errors.hpp>
#include <genlfd/task_model.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: %s MODEL IMAGE [DEPTH.npy]\n", argv[0]);
    return 2;
  }
  try {
    const genlfd::TaskModel model = genlfd::TaskModel::load(argv[1]);
    const cv::Mat image = genlfd::read_image(argv[2]);
    const cv::Mat depth = argc == 4 ? genlfd::read_depth(argv[3]) : cv::Mat();
    const genlfd::TaskPath path = model.reproduce(model.locate(image, depth));

    for (size_t c = 0; c < path.columns.size(); ++c) std::printf("%s%s", c ? "," : "", path.columns[c].c_str());
    std::printf("\n");
    for (Eigen::Index i = 0; i < path.values.rows(); ++i)
      for (Eigen::Index c = 0; c < path.values.cols(); ++c)
        std::printf("%.17g%s", path.values(i, c), c + 1 < path.values.cols() ? "," : "\n");
    for (size_t p = 0; p < path.frames.names.size(); ++p)
      std::fprintf(stderr, "%s at (%.4f, %.4f) m, %.3f rad%s\n", path.frames.names[p].c_str(),
                   path.frames.poses(p, 0), path.frames.poses(p, 1), path.frames.poses(p, 2),
                   path.frames.seen[p] ? "" : " (inferred from its group)");
    return 0;
  } catch (const genlfd::Error& e) {
    std::fprintf(stderr, "reproduce_from_image: %s\n", e.what());
    return 1;
  }
}
