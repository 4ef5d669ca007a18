# estimation: CvKalmanFilter (positions) and PoseEkf (quaternion error-state EKF).
tvcbf_module(estimation SOURCES covariance_check.cc cv_kalman.cc pose_ekf.cc MODULES geometry)
tvcbf_test(cv_kalman_test SOURCES test/cv_kalman_test.cc MODULES estimation)
tvcbf_test(cv_kalman_alloc_test SOURCES test/cv_kalman_alloc_test.cc MODULES estimation ALLOC)
tvcbf_test(pose_ekf_test SOURCES test/pose_ekf_test.cc MODULES estimation)
tvcbf_test(pose_ekf_alloc_test SOURCES test/pose_ekf_alloc_test.cc MODULES estimation ALLOC)
