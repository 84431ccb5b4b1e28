# A block of samples from a data-acquisition board's analog inputs, in volts (no standard
# message carries stamped multi-channel samples). The Delta's strain gauges: 12 channels,
# 40 samples per control period.
std_msgs/Header header      # stamp: the time of the block's last sample
float64 sample_rate_hz      # samples per second and channel
uint32 channels             # interleaved: data[i * channels + c] is sample i of channel c
float32[] data              # volts
