//! `cbf kin --urdf FILE --base LINK --tip LINK (--q Q0,Q1,... | --q-file FILE.json)`.

use crate::fail::Failure;
use clap::{ArgGroup, Args};
use robot_kin::SerialChain;
use sim::kin_report::kin_report;
use std::path::PathBuf;

#[derive(Debug, Args)]
#[command(group(ArgGroup::new("config").required(true).args(["q", "q_file"])))]
pub struct KinArgs {
    /// The URDF file.
    #[arg(long)]
    urdf: PathBuf,
    /// Base link of the chain (positions and Jacobians are in its frame).
    #[arg(long)]
    base: String,
    /// Tip link of the chain (the frame whose pose and Jacobian are printed).
    #[arg(long)]
    tip: String,
    /// One configuration, comma-separated joint values (rad, or m for prismatic joints).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    q: Option<Vec<f64>>,
    /// A JSON file holding a list of configurations (each a list of joint values).
    #[arg(long)]
    q_file: Option<PathBuf>,
}

pub fn kin(args: &KinArgs) -> Result<(), Failure> {
    let urdf = args.urdf.display();
    let chain = SerialChain::from_urdf_file(&args.urdf, &args.base, &args.tip)
        .map_err(|e| Failure::input(format!("{urdf}: {e}")))?;
    let (qs, source) = match (&args.q, &args.q_file) {
        (Some(q), _) => (vec![q.clone()], "--q".to_owned()),
        (None, Some(path)) => {
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(path)
                .map_err(|e| Failure::input(format!("{shown}: cannot read: {e}")))?;
            let qs: Vec<Vec<f64>> = serde_json::from_str(&text).map_err(|e| {
                Failure::input(format!(
                    "{shown}: expected a JSON list of configurations (lists of numbers): {e}"
                ))
            })?;
            (qs, shown)
        }
        (None, None) => return Err(Failure::input("give --q or --q-file")),
    };
    let report = kin_report(&chain, &qs).map_err(|e| Failure::input(format!("{source}: {e}")))?;
    let json = serde_json::to_string(&report).map_err(Failure::runtime)?;
    println!("{json}");
    Ok(())
}
