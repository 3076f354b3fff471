//! Prints the task workspace pardyn finds for each preset (`pardyn::task_space::find`).

fn main() {
    for (name, _) in pardyn::model::PRESETS {
        let model = pardyn::Model::preset(name).expect("presets are valid");
        let f = pardyn::task_space::find(&model);
        println!(
            "{name}: radius {:.4} m, angle {:.2} deg (alone: {:.4} m, {:.2} deg); file: {:?}",
            f.radius,
            f.angle.to_degrees(),
            f.radius_alone,
            f.angle_alone.to_degrees(),
            model.workspace()
        );
    }
}
