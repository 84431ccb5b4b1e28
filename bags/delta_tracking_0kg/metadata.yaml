rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 325721840604
  files:
  - duration:
      nanoseconds: 325721840604
    message_count: 118782
    path: delta_tracking_0kg.mcap
    starting_time:
      nanoseconds_since_epoch: 1797187235726137907
  message_count: 118782
  relative_file_paths:
  - delta_tracking_0kg.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797187235726137907
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 654
    topic_metadata:
      name: /delta/operating_state
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: transient_local
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: lab_robots_msgs/msg/OperatingState
      type_description_hash: 
        RIHS01_b4605862cfd9858e9d87209503b8cd1a86f717ddfa6ebb3eb07ad08426b35fa1
  - message_count: 86218
    topic_metadata:
      name: /delta/measured_cp
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: best_effort
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 31854
    topic_metadata:
      name: /delta/setpoint_cp
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: best_effort
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 56
    topic_metadata:
      name: /delta/trajectory/segment
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 0
        durability: transient_local
        history: unknown
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: lab_robots_msgs/msg/StringStamped
      type_description_hash: 
        RIHS01_aea6b4393d4844cfa80609d410e86afc23a4b8f414d92736eceb04c5a561d9b8
  version: 9
