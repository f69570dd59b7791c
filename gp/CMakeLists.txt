# Eigen is public: gp/friction_field.h includes <Eigen/Core>.
fasp_module(gp DEPS Eigen3::Eigen)
